#!/usr/bin/env bash
# Runs a weldmap binary over every fixture in models/ (inspect, mesh to every format, sweep,
# assemblies) and writes each run's files and stdout/stderr into OUTDIR, with one sha256 line a
# file in OUTDIR/SHA256SUMS. The reports' wall times (timings_ms) and the "took" lines are
# removed first, so two binaries that mesh alike give equal sums:
#   scripts/fixture_outputs.sh OLD_BINARY /tmp/old; scripts/fixture_outputs.sh target/release/weldmap /tmp/new
#   diff /tmp/old/SHA256SUMS /tmp/new/SHA256SUMS
set -uo pipefail
bin=$(realpath "$1")
out=$2
models=$(realpath "$(dirname "$0")/../models")
rm -rf "$out" && mkdir -p "$out"
cd "$out" || exit 2
run() { # name, then the arguments
  local name=$1
  shift
  "$bin" "$@" >"$name.stdout" 2>"$name.stderr"
  echo "exit $?" >>"$name.stdout"
}
for step in "$models"/*.step "$models"/truck_panel.json; do
  base=$(basename "${step%.*}")
  welds=()
  [ -f "$models/${base}_welds.csv" ] && welds=(--welds "$models/${base}_welds.csv")
  run "$base.inspect" inspect "$step" --size 5
  for size in 4 8; do
    o="$base.s$size"
    run "$o" mesh "$step" "${welds[@]}" --size "$size" --fallback tri \
      -o "$o.obj" -o "$o.glb" -o "$o.gltf" -o "$o.bdf" -o "$o.inp" -o "$o.vtu" -o "$o.msh" \
      --report "$o.json" --svg "$o.svg"
  done
  run "$base.snap" mesh "$step" "${welds[@]}" --size 6 --method snap --fallback tri -o "$base.snap.obj" --report "$base.snap.json"
  run "$base.counts" mesh "$step" --counts 7,3 --fallback tri -o "$base.counts.glb" -o "$base.counts.msh"
done
for solid in bearing_sector bspline_top_block lofted_block; do
  o="$solid.sweep"
  run "$o" sweep "$models/$solid.step" --welds "$models/${solid}_loads.csv" --size 6 --compare \
    -o "$o.vtu" -o "$o.inp" -o "$o.bdf" -o "$o.msh" -o "$o.glb" --report "$o.json" --svg "$o.svg"
done
run lap_joint.asm mesh "$models/lap_joint.step" --welds "$models/lap_joint_welds.csv" --size 5 \
  --thickness 1.5,1.0 --connect cweld -o lap_joint.asm.bdf -o lap_joint.asm.inp --report lap_joint.asm.json
run lap_joint.mcf mesh "$models/lap_joint.step" --welds "$models/lap_joint_welds.mcf" --size 5 -o lap_joint.mcf.obj
run lap_joint.xml mesh "$models/lap_joint.step" --welds "$models/lap_joint_welds.xml" --size 5 -o lap_joint.xml.obj
run stack3.asm mesh "$models/stack3.step" --welds "$models/stack3_welds.csv" --size 5 --connect rbe2 \
  -o stack3.asm.bdf -o stack3.asm.vtu --report stack3.asm.json
run hat_floor.asm mesh "$models/hat_floor_floor.step" "$models/hat_floor_hat.step" --welds "$models/hat_floor_welds.csv" \
  --size 6 --connect bar -o hat_floor.asm.bdf -o hat_floor.asm.glb --report hat_floor.asm.json
mkdir -p batch_in && cp "$models"/hat_channel.step "$models"/hat_channel_welds.csv "$models"/semi_annulus.step batch_in/
run batch batch batch_in -o batch_out --size 6 --format glb,bdf --jobs 2
rm -rf batch_in
# wall times and the temporary directory's name are not the mesh's
find . -type f \( -name '*.json' -o -name '*.stdout' -o -name '*.stderr' -o -name '*.csv' \) -print0 |
  xargs -0 sed -i -E -e 's/"(analyse|grid|quality|fill|seconds|time_ms)": [0-9.eE+-]+/"\1": T/g' \
    -e 's/[0-9]+(\.[0-9]+)? ?(ms|s)\b/T/g' -e "s#$out#OUT#g"
# the batch CSV's seconds column
sed -i -E 's/,[0-9]+\.[0-9]{3},([^,]*)$/,T,\1/' batch_out/summary.csv
find . -type f ! -name SHA256SUMS -print0 | sort -z | xargs -0 sha256sum >SHA256SUMS
echo "$(wc -l <SHA256SUMS) files in $out/SHA256SUMS"
