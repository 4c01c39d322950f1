#!/usr/bin/env bash
# `make demo`'s job (scripts/demo.sh) on a machine with no database yet: a
# fresh var/ directory, no SIMCOV_DB. The mission must end up in the
# embedded cluster the demo starts, and `simcov missions list` must show it.
#   demo_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1
build_dir=$(cd "$2" && pwd)
var_dir=$(mktemp -d "${TMPDIR:-/tmp}/simcov-demo-test.XXXXXX")
chmod 755 "$var_dir"  # the cluster may run as the postgres user
export SIMCOV_VAR_DIR=$var_dir
unset SIMCOV_DB
cleanup() {
  "$build_dir/bin/simcov" db stop >/dev/null 2>&1 || true
  rm -rf "$var_dir"
}
trap cleanup EXIT

cd "$source_dir"
scripts/demo.sh "$build_dir" >"$var_dir/demo.out" 2>"$var_dir/demo.err" || {
  echo "scripts/demo.sh failed:"
  cat "$var_dir/demo.out" "$var_dir/demo.err"
  exit 1
}
cat "$var_dir/demo.out"
id=$(sed -n 's/^stored as mission \([0-9][0-9]*\)$/\1/p' "$var_dir/demo.err")
if [[ -z $id ]]; then
  echo "no 'stored as mission N' line; stderr was:"
  cat "$var_dir/demo.err"
  exit 1
fi
[[ -d $var_dir/pg ]] || { echo "no embedded cluster under $var_dir/pg"; exit 1; }
# The list printed by the demo, and a new query, both show the mission.
grep -Eq "^ *$id +[0-9]{4}-" "$var_dir/demo.out" ||
  { echo "missions list of the demo does not show mission $id"; exit 1; }
"$build_dir/bin/simcov" missions list --json |
  grep -q "\"id\":$id," || { echo "mission $id not in missions list --json"; exit 1; }
"$build_dir/bin/simcov" missions show "$id" | grep -q "scenario-a" ||
  { echo "missions show $id does not name scenario-a"; exit 1; }
echo "demo stored mission $id in the embedded cluster at $var_dir/pg"
