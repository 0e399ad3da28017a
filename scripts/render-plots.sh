#!/bin/sh
# Every kind of picture gearvib draws, made from the bundled scenes and rendered to PNG as a
# user's browser shows it (headless Chromium), so that the plots are read as pictures and not
# only as SVG text. Usage: scripts/render-plots.sh [OUT_DIR] (default out/plots); needs a
# build in build/ (scripts/build.sh) and, for the PNGs, chromium (apt-get install chromium).
set -eu
cd "$(dirname "$0")/.."
out=${1:-out/plots}
mkdir -p "$out"
g=build/apps/gearvib/gearvib
s=scenes
$g modes $s/n2_dual_mesh.toml -q --plot "$out/modes_n2_"
$g response $s/n1_spur_pair.toml -q --family "mesh[1].stiffness=2e8:6e8:2e8" --output force:1 \
  --output acc:gear1.u_y --svg "$out/response_family.svg"
$g response $s/n1_spur_pair.toml -q --unit-error --output disp:gear1.u_y --svg "$out/response_unit_error.svg"
$g sweep $s/n3_trihelical.toml -q --set "mesh[3].position_angle=0:360:10" --measure frequencies \
  --frequencies 6 --measure power --plot "$out/sweep1d_"
$g sweep $s/n3_trihelical.toml -q --set "mesh[2].position_angle=0:360:30" \
  --set "mesh[3].position_angle=0:360:30" --measure power --plot "$out/sweep2d_"
$g campbell $s/n2_dual_mesh.toml -q --to-rpm 6000 --svg "$out/campbell_n2.svg"
$g campbell $s/n3_trihelical.toml -q --rpm 1200 --svg "$out/campbell_n3.svg"
$g response $s/n2_dual_mesh.toml -q --svg "$out/response_n2_marks.svg"
$g sweep $s/n2_dual_mesh.toml -q --set "mesh[2].position_angle=0:360:10" --set "mesh[1].pressure_angle=15:30:1" \
  --measure frequencies --frequencies 1 --plot "$out/sweep2d_n2_"
if [ -x build/apps/gearvib/gearvib-fem ]; then
  $g compare $s/n1_spur_pair.toml -q --report "$out/compare_n1" || true  # a FAIL still writes the report
  $g compare examples/attribution/soft_gear_pair.toml -q --report "$out/compare_soft_gear" || true  # clipped bars
fi
if ! command -v chromium >/dev/null 2>&1; then
  echo "render-plots: SVGs in $out; install chromium to render them to PNG" >&2
  exit 0
fi
find "$out" -name '*.svg' | while read -r svg; do
  height=$(sed -n 's/.*<svg[^>]* height="\([0-9.]*\)".*/\1/p' "$svg" | head -n 1)
  width=$(sed -n 's/.*<svg[^>]* width="\([0-9.]*\)".*/\1/p' "$svg" | head -n 1)  # a bar chart widens for its labels
  chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size="${width:-1100}","${height:-520}" \
    --screenshot="${svg%.svg}.png" "file://$(realpath "$svg")" >/dev/null 2>&1
done
echo "render-plots: SVGs and PNGs in $out"
