#!/usr/bin/env bash
# Parts that touch, the full sweep (CI runs a few of these cases in tests/eval/contact_eval_test).
# Every shared ground-truth avatar but CesiumMan (its own walk is not a rest it can leave), in its
# T rest and in relaxed rests made by ../shared/tools/gt-avatars/relaxed.py: arms 60-88 degrees
# down (30 degrees off the torso to touching), elbows 0-60, thighs together, with and without a
# ball held in the right hand. Each is scored by `splatrig eval --skinning` with nearest-bone and
# with contact-aware binding (DQS, the default skinning); prints a markdown table.
#   bench/contact_sweep.sh [WORK_DIR]    (needs ./run build, python3 with numpy, ../shared)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
cli=${SPLATRIG_CLI:-$root/build/bin/splatrig}
shared=${SPLATRIG_SHARED_DIR:-$root/../shared}
work=${1:-$root/build/contact_sweep}
tool=$shared/tools/gt-avatars/relaxed.py
[ -x "$cli" ] || { echo "contact_sweep: build first (./run build)" >&2; exit 2; }
[ -f "$tool" ] || { echo "contact_sweep: $tool not found (../shared is missing)" >&2; exit 2; }
/usr/bin/python3 -c "import numpy" 2>/dev/null || { echo "contact_sweep: python3-numpy missing" >&2; exit 2; }
mkdir -p "$work"
# tag arm elbow thigh prop
variants="rest - - - -
a88e0 88 0 4 0
a82e30 82 30 4 0
a70e60 70 60 3 0
a60e15 60 15 2 0
prop 82 30 4 0.12"
avatars="quaternius_men_casual quaternius_men_suit quaternius_women_casual quaternius_women_suit animeboy_vroid"
for av in $avatars; do
  while read -r tag arm elbow thigh prop; do
    dir=$shared/data/avatars/$av
    if [ "$tag" != rest ]; then
      dir=$work/$av.$tag
      [ -f "$dir/posed_5.json" ] || /usr/bin/python3 "$tool" "$shared/data/avatars/$av" "$dir" \
        --arm "$arm" --elbow "$elbow" --thigh "$thigh" --prop "$prop" >/dev/null
    fi
    extra=()
    [ "$tag" = prop ] && extra=(--prop-from "$(/usr/bin/python3 -c "import json; print(json.load(open('$shared/data/avatars/$av/weights.json'))['count'])")")
    for b in nearest contact; do
      out=$work/$av.$tag.$b.json
      if [ ! -s "$out" ]; then
        "$cli" eval --skinning "$dir" --binding "$b" --json "${extra[@]}" >"$out.tmp" 2>"$out.err" &&
          mv "$out.tmp" "$out" || echo "contact_sweep: $av $tag $b failed: $(tail -1 "$out.err")" >&2
      fi
    done
  done <<<"$variants"
done
/usr/bin/python3 - "$work" "$avatars" <<'PY'
import json, sys, os
work, avatars = sys.argv[1], sys.argv[2].split()
tags = ['rest', 'a88e0', 'a82e30', 'a70e60', 'a60e15', 'prop']
print('| avatar | rest | pose | mean cm | near cm | open % | contact cm | contact share of open | prop cm |')
print('|---|---|---|---|---|---|---|---|---|')
worst = {}
for av in avatars:
    for tag in tags:
        runs = {}
        for b in ('nearest', 'contact'):
            p = os.path.join(work, '%s.%s.%s.json' % (av, tag, b))
            if os.path.exists(p) and os.path.getsize(p) > 0: runs[b] = json.load(open(p))['avatars'][0]
        if len(runs) < 2: continue
        for pn, pc in zip(runs['nearest']['poses'], runs['contact']['poses']):
            f = lambda key, fmt='%.2f': '%s -> %s' % (fmt % pn['dqs'].get(key, 0), fmt % pc['dqs'].get(key, 0))
            print('| %s | %s | %d %s | %s | %s | %s | %s | %s | %s |' % (
                av.replace('quaternius_', ''), tag, pc['k'], pc['name'].replace('_from_relaxed', ''),
                f('mean_cm'), f('near_mean_cm'), f('gap_percent'), f('contact_mean_cm'),
                f('contact_gap_share'), f('prop_mean_cm') if 'prop_mean_cm' in pc['dqs'] or 'prop_mean_cm' in pn['dqs'] else '-'))
            if tag != 'rest' and 'twist' not in pc['name']:
                for key in ('mean_cm', 'near_mean_cm', 'gap_percent', 'contact_mean_cm'):
                    worst[key] = max(worst.get(key, 0), pc['dqs'][key])
print()
print('worst over the relaxed variants, twist aside (contact-aware): ' + ', '.join('%s %.2f' % kv for kv in sorted(worst.items())))
PY
