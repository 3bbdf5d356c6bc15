# Moves one boundary of a TextGrid the way an animator does in Praat's editor (the boundary
# between interval I and I+1 of tier T goes to NEW_TIME, both labels kept), and saves the
# result with Praat's own writer: Save as text file.
# Usage: praat --run praat_move_boundary.praat IN.TextGrid OUT.TextGrid TIER I NEW_TIME
form Move a boundary
  sentence In_path
  sentence Out_path
  natural Tier 1
  natural Interval 1
  positive New_time 0.5
endform
grid = Read from file: in_path$
left$ = Get label of interval: tier, interval
right$ = Get label of interval: tier, interval + 1
Remove right boundary: tier, interval
Insert boundary: tier, new_time
Set interval text: tier, interval, left$
Set interval text: tier, interval + 1, right$
Save as text file: out_path$
