#!/usr/bin/env bash
# Remake the README's viewer pictures in docs/: weldmap's GLBs rendered by three.js in headless
# Chromium (render.mjs). Needs: apt install chromium; (cd scripts/viewer && npm ci); cargo build --release
set -euo pipefail
cd "$(dirname "$0")/../.."
w=target/release/weldmap
r="node scripts/viewer/render.mjs"
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
for m in snap constrained; do
  $w mesh models/semi_annulus.step --welds models/semi_annulus_welds.csv --size 3 --method $m -o "$t/semi_$m.glb" > /dev/null
done
$r docs/view_semi_annulus.png "$t/semi_snap.glb" "$t/semi_constrained.glb" --view 0,0,1 --up 0,1,0 \
  --size 700x420 --title "snap: nearest node dragged onto each weld","constrained: grid lines through the welds"
$w mesh models/hat_channel.step --welds models/hat_channel_welds.csv --size 5 -o "$t/hat.glb" > /dev/null
$r docs/view_hat_channel.png "$t/hat.glb" --view 0.6,-1,0.9 --size 900x500
$w mesh models/hat_floor_hat.step models/hat_floor_floor.step --welds models/hat_floor_welds.csv --size 5 \
  -o "$t/hat_floor.glb" > /dev/null
$w mesh models/stack3.step --welds models/stack3_welds.csv --size 5 -o "$t/stack.glb" > /dev/null
$r docs/view_hat_floor.png "$t/hat_floor.glb" --view 0.6,-1,0.9 --size 900x500
$r docs/view_stack_connectors.png "$t/stack.glb" --view 0.2,-1,0.35 --centre 0.05,0.03,0.0012 --width 0.016 \
  --size 900x420 --opacity 0.3 --title "three sheets 1.2 mm apart: a weld's connectors 1-2 and 2-3"
$w sweep models/bearing_sector.step --welds models/bearing_sector_loads.csv --size 5 --method snap -o "$t/b_snap.glb" > /dev/null
$w sweep models/bearing_sector.step --welds models/bearing_sector_loads.csv --size 5 -o "$t/b_con.glb" > /dev/null
$r docs/view_bearing.png "$t/b_snap.glb" "$t/b_con.glb" --view 0.5,0.87,0.45 --size 600x400 \
  --title "snap (Fig. 7)","constrained (Fig. 8)"
for c in node element; do
  $w mesh models/holed_flange.step --size 4 --fallback tri --colour-by $c -o "$t/flange_$c.glb" > /dev/null
done
$r docs/view_holed_flange.png "$t/flange_node.glb" "$t/flange_element.glb" --view 0.5,-1,0.8 --size 700x400 \
  --title "--colour-by node (default)","--colour-by element"
