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
    s = Get starting point: t, i
    e = Get end point: t, i
    label$ = Get label of interval: t, i
    appendInfoLine: name$, tab$, fixed$(s, 6), tab$, fixed$(e, 6), tab$, label$
  endfor
endfor
