#!/usr/bin/env bash
# The architecture as a test (README, "Architecture"): every module includes only the modules
# of the layers below it, and each heavy dependency stays where the README says it is. Reads
# the #include lines of the sources; prints every violation and exits 1 if there is one.
# Usage: check_layers.sh REPO_ROOT
set -euo pipefail
cd "$1"
declare -A allowed=(
  [common]=""
  [plot]="common"
  [terrain]="common"
  [dynamics]="common"
  [bipedal_slip]="common"
  [multibody]="common"
  [execution]="common dynamics bipedal_slip multibody terrain"
  [mujoco]="common dynamics bipedal_slip multibody terrain execution"
  [planner]="common dynamics terrain"
  [regulation]="common dynamics terrain"
  [io]="common terrain dynamics bipedal_slip multibody execution mujoco planner regulation"
  [render]="common plot terrain dynamics bipedal_slip multibody execution mujoco planner regulation io"
)
bad=0
for m in "${!allowed[@]}"; do
  [ -d "$m" ] || { echo "layers: module folder $m is missing"; bad=1; continue; }
  while IFS= read -r line; do
    file=${line%%:*}
    used=$(sed -E 's#.*slipstep/([a-z_]+)/.*#\1#' <<<"$line")
    [ "$used" = "$m" ] && continue
    [[ " ${allowed[$m]} " == *" $used "* ]] && continue
    echo "layers: $file includes slipstep/$used (module $m may use: ${allowed[$m]:-nothing})"
    bad=1
  done < <(grep -rHoE '#include [<"]slipstep/[a-z_]+/[^>"]+' "$m" || true)
  grep -rqE '#include [<"](slipstep/app|jobs/)' "$m" && { echo "layers: $m includes the application"; bad=1; }
done
# Third-party libraries stay where they belong.
check() {  # pattern, allowed path regex, what
  local hits
  hits=$(grep -rlE "$1" common plot terrain dynamics bipedal_slip multibody execution mujoco planner regulation io render app \
         | grep -vE "$2" || true)
  [ -z "$hits" ] || { echo "layers: $3 outside its place:" $hits; bad=1; }
}
check '#include <CGAL/' '^terrain/src/' 'CGAL'
check '#include <(ompl/|boost/graph/)' '^planner/src/' 'OMPL / Boost.Graph'
check '#include <nlohmann/' '^(io|app)/' 'nlohmann-json'
check '#include <nlopt' '^execution/src/robots/guo4/' 'NLopt'
check '#include <mujoco/' '^mujoco/src/' 'MuJoCo'
[ "$bad" -eq 0 ] && echo "layers: every module uses only the layers below it"
exit "$bad"
