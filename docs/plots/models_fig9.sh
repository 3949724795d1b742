#!/usr/bin/env bash
# Redraws docs/models_fig9.png: Fig. 9 with the three models
# (examples/geometrically_exact_two_link.yaml with 6 modes per link, the same with
# model: nonlinear, and with model: first_order and the paper's 2 modes per link: with more
# its B(q) loses definiteness within milliseconds).
#   docs/plots/models_fig9.sh path/to/flexlink
set -euo pipefail
cli=${1:?usage: docs/plots/models_fig9.sh path/to/flexlink}
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
example="$root/examples/geometrically_exact_two_link.yaml"
for model in nonlinear first_order; do
  sed "s/^model: geometrically_exact/model: $model/" "$example" > "$work/$model.yaml"
done
for scenario in fig9 fig9_1Nm; do
  six=(--set 'links[0].modes=6' --set 'links[1].modes=6')
  "$cli" simulate "$example" --scenario "$scenario" "${six[@]}" -o "$work/ge_$scenario.csv"
  "$cli" simulate "$work/nonlinear.yaml" --scenario "$scenario" "${six[@]}" \
    -o "$work/nl_$scenario.csv"
  # (the first-order model stops where B(q) loses definiteness: its CSV ends there)
  "$cli" simulate "$work/first_order.yaml" --scenario "$scenario" --set 'links[0].modes=2' \
    --set 'links[1].modes=2' -o "$work/fo_$scenario.csv" || true
done
gnuplot -e "dir='$work'; out='$root/docs/models_fig9.png'" "$root/docs/plots/models_fig9.gp"
echo "flexlink: wrote $root/docs/models_fig9.png"
