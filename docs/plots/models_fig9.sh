#!/usr/bin/env bash
# Redraws docs/models_fig9.png: Fig. 9 with the three models
# (examples/geometrically_exact_two_link.yaml, 6 modes per link, and the same file with
# model: nonlinear and model: first_order).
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
  "$cli" simulate "$example" --scenario "$scenario" -o "$work/ge_$scenario.csv"
  "$cli" simulate "$work/nonlinear.yaml" --scenario "$scenario" -o "$work/nl_$scenario.csv"
  # (the first-order model stops where B(q) loses definiteness: its CSV ends there)
  "$cli" simulate "$work/first_order.yaml" --scenario "$scenario" -o "$work/fo_$scenario.csv" || true
done
gnuplot -e "dir='$work'; out='$root/docs/models_fig9.png'" "$root/docs/plots/models_fig9.gp"
echo "flexlink: wrote $root/docs/models_fig9.png"
