#!/usr/bin/env bash
# Regenerates the paper's studies (Figures 4-9) on the example scenes: SVG pictures and the CSV
# behind each in docs/figures/. Run from the repository root after scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
g=build/apps/gearvib/gearvib
out=docs/figures
mkdir -p "$out" out
# Figure 4: output-gear tangential acceleration r_g2 theta''_xg2 of the n = 2 scene, in-phase
# error of 7 harmonics on both meshes, against the mesh frequency (a speed sweep).
$g response scenes/n2_dual_mesh.toml --from 200 --to 3000 --step 2 --output tangential_acc:gear2 \
  --csv $out/fig4_n2_output_gear.csv --svg $out/fig4_n2_output_gear.svg
# Figure 5: the same with the phase of every harmonic of e2 from 0 to 315 deg by 45 deg.
$g response scenes/n2_dual_mesh.toml --from 200 --to 3000 --step 2 --output tangential_acc:gear2 \
  --family "mesh[2].transmission_error.phase=0:315:45" --csv $out/fig5_n2_phase.csv --svg $out/fig5_n2_phase.svg
# Figure 6: mesh force per unit error, fundamental harmonic of e_i applied alone, gamma_1 = +1 and -1.
for i in 1 2 3; do
  $g response scenes/n3_trihelical.toml --axis excitation --from 500 --to 5000 --step 5 --unit-error \
    --harmonics 1 --excite $i --output force:$i --family "rotation=-1:1:2" \
    --csv $out/fig6_n3_force$i.csv --svg $out/fig6_n3_force$i.svg
done
# Figure 7: natural frequencies against beta_3 (beta_1 = beta_2 = 0), tracked by MAC.
$g sweep scenes/n3_trihelical.toml --set "mesh[3].position_angle=0:360:2" --measure frequencies \
  --frequencies 25 --csv $out/fig7_n3_frequencies.csv --plot $out/fig7_n3_
# Figures 8 and 9: beta_2 x beta_3 maps (1 deg) of the peak mesh forces and mesh powers over
# 1-3 kHz (2 Hz), all three fundamental errors applied together, per unit error.
$g sweep scenes/n3_trihelical.toml --set "mesh[2].position_angle=0:360:1" --set "mesh[3].position_angle=0:360:1" \
  --measure peak_force:1 --measure peak_force:2 --measure peak_force:3 --measure power:1 --measure power:2 \
  --measure power:3 --measure power --unit-error --harmonics 1 --band 1000:3000 --band-step 2 --timing \
  --csv out/fig8_9_n3_maps.csv --plot $out/fig8_9_n3_
# (the 1-degree table is 17 MB: it goes to out/, which git ignores; the pictures come from it)
