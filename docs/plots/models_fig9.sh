#!/usr/bin/env bash
# Redraws docs/models_fig9.png: Fig. 9 with both models (examples/nonlinear_two_link.yaml).
#   docs/plots/models_fig9.sh path/to/flexlink
set -euo pipefail
cli=${1:?usage: docs/plots/models_fig9.sh path/to/flexlink}
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
example="$root/examples/nonlinear_two_link.yaml"
sed 's/^model: nonlinear/model: first_order/' "$example" > "$work/first_order.yaml"
"$cli" simulate "$example" --scenario fig9 -o "$work/nl.csv"
"$cli" simulate "$work/first_order.yaml" --scenario fig9 -o "$work/fo.csv" || true  # stops early
"$cli" simulate "$example" --scenario fig9_1Nm -o "$work/nl_1Nm.csv"
gnuplot -e "dir='$work'; out='$root/docs/models_fig9.png'" "$root/docs/plots/models_fig9.gp"
echo "flexlink: wrote $root/docs/models_fig9.png"
