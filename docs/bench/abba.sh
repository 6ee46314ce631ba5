#!/bin/bash
# ABBA quads of two whitted binaries on one scene: old new new old, PAIRS times; prints each
# quad's old/new ratio of the render phase ("render X s" of the summary line) and the medians.
# Usage: OLD=path NEW=path docs/bench/abba.sh SCENE PAIRS [render options...]
scene=$1; pairs=$2; shift 2
declare -A bins=([old]="${OLD:?set OLD}" [new]="${NEW:?set NEW}")
for i in $(seq $pairs); do
  line=""
  for b in old new new old; do
    t=$(${bins[$b]} render $scene "$@" -o /tmp/abba-$b.png 2>&1 | grep -o 'render [0-9.]* s' | awk '{print $2}')
    line="$line $t"
  done
  echo $line
done | python3 -c "
import sys,statistics
r=[]; o=[]; n=[]
for l in sys.stdin:
    a,b,c,d=map(float,l.split()); r.append((a+d)/(b+c)); o+= [a,d]; n+=[b,c]
print('old/new ratios', ' '.join(f'{x:.3f}' for x in r))
print(f'median ratio {statistics.median(r):.3f}; old median {statistics.median(o):.3f} new median {statistics.median(n):.3f}')"
