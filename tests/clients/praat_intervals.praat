# Prints every interval of every tier of a TextGrid as Praat reads it:
#   tier<TAB>start<TAB>end<TAB>label   (seconds with 6 decimals)
# Usage: praat --run praat_intervals.praat FILE.TextGrid
form Print intervals
  sentence Path
endform
grid = Read from file: path$
tiers = Get number of tiers
for t to tiers
  name$ = Get tier name: t
  isInterval = Is interval tier: t
  if not isInterval
    exitScript: "tier ", t, " is not an interval tier"
  endif
  n = Get number of intervals: t
  for i to n
    tStart = Get start time of interval: t, i
    tEnd = Get end time of interval: t, i
    label$ = Get label of interval: t, i
    appendInfoLine: name$, tab$, fixed$(tStart, 6), tab$, fixed$(tEnd, 6), tab$, label$
  endfor
endfor
