# Prints "INDEX<TAB>END" of the first interval of tier T labelled LABEL, as Praat reads the file.
# Usage: praat --run praat_find_interval.praat FILE.TextGrid TIER LABEL
form Find an interval
  sentence Path
  natural Tier 1
  sentence Label being
endform
grid = Read from file: path$
n = Get number of intervals: tier
for i to n
  text$ = Get label of interval: tier, i
  if text$ = label$
    tEnd = Get end time of interval: tier, i
    appendInfoLine: i, tab$, fixed$(tEnd, 6)
    exitScript ()
  endif
endfor
exitScript: "no interval labelled ", label$
