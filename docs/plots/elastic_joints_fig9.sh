#!/usr/bin/env bash
# Redraws docs/elastic_joints_fig9.png: Fig. 9 on the paper's arm with rigid joints
# (examples/de_luca_siciliano_1991.yaml) and with elastic joints and motors
# (examples/elastic_joints.yaml, the same 0.2 N m through the gears), both by CVODE.
#   docs/plots/elastic_joints_fig9.sh path/to/flexlink
set -euo pipefail
cli=${1:?usage: docs/plots/elastic_joints_fig9.sh path/to/flexlink}
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" simulate "$root/examples/de_luca_siciliano_1991.yaml" --scenario fig9 --integrator cvode \
  --rtol 1e-8 --atol 1e-10 -o "$work/rigid.csv"
"$cli" simulate "$root/examples/elastic_joints.yaml" --scenario fig9 -o "$work/elastic.csv"
gnuplot -e "dir='$work'; out='$root/docs/elastic_joints_fig9.png'" \
  "$root/docs/plots/elastic_joints_fig9.gp"
echo "flexlink: wrote $root/docs/elastic_joints_fig9.png"
