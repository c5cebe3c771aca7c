#!/usr/bin/env bash
# The main job on the bundled potmesil scene (Potmesil & Chakravarty §4): render it through a pinhole (flat and
# deep), refocus it at three settings of the paper's Table 1 — the flat render by eq. 22 and the deep render with
# occlusion — render each setting's thin-lens ground truth, and write EXRs plus PNG sheets (pinhole | eq. 22 |
# deep | thin-lens reference) into OUTDIR. Then the bundled fog puff (samples/puff.vdb) is turned into deep
# samples for the same camera, merged with the surfaces and refocused with them.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out}
tool=${FOCUSTOOL:-build/focustool}
size=384
mkdir -p "$out"
scene=(--scene samples/potmesil.json)
camera="focal=55:sensor=30:units=mm"

"$tool" "${scene[@]}" --render:mode=pinhole:width=$size:height=$size:supersample=3 -o:type=float "$out/potmesil_pinhole.exr"
"$tool" "${scene[@]}" --render:mode=deep:width=$size:height=$size:hits=all -o:type=float "$out/potmesil_deep.exr"
# Table 1 rows 12c (f/5.6 at the cube), 12d (f/5.6 at the sphere) and 13b (f/11 at the background).
for row in "12c 5.6 550" "12d 5.6 290" "13b 11 980"; do
    read -r fig fstop focus <<<"$row"
    lens="--lens:$camera:fstop=$fstop:focus=$focus"
    "$tool" "$out/potmesil_pinhole.exr" $lens --defocus:method=potmesil:psf=lommel -o "$out/potmesil_${fig}_eq22.exr"
    "$tool" "$out/potmesil_deep.exr" $lens --defocus:psf=lommel -o "$out/potmesil_$fig.exr"
    "$tool" "${scene[@]}" $lens --render:mode=thinlens:width=$size:height=$size:spp=64 -o "$out/potmesil_${fig}_thinlens.exr"
    "$tool" "$out/potmesil_pinhole.exr" --ch R,G,B,A "$out/potmesil_${fig}_eq22.exr" --ch R,G,B,A \
        "$out/potmesil_$fig.exr" --ch R,G,B,A "$out/potmesil_${fig}_thinlens.exr" --ch R,G,B,A \
        --mosaic:pad=4 4 -o "$out/potmesil_$fig.png"
    echo "$out/potmesil_$fig.png: pinhole | eq. 22 | deep, f/$fstop at $focus mm | thin-lens reference"
done
# Fog and surfaces refocused together (row 12d's lens): the puff as deep volume samples through the deep
# render's camera, merged with it, then pinhole (flattened) | refocused.
"$tool" samples/puff.vdb --camera:from="$out/potmesil_deep.exr" --vdbdeep -o:type=float "$out/puff_deep.exr"
"$tool" "$out/potmesil_deep.exr" "$out/puff_deep.exr" --deepmerge -o:type=float "$out/potmesil_fog_deep.exr"
"$tool" "$out/potmesil_fog_deep.exr" --flatten --ch R,G,B,A \
    "$out/potmesil_fog_deep.exr" --lens:$camera:fstop=5.6:focus=290 --defocus:psf=lommel --ch R,G,B,A \
    --mosaic:pad=4 2 -o "$out/potmesil_fog_12d.png"
echo "$out/potmesil_fog_12d.png: fog and surfaces, pinhole | refocused f/5.6 at 290 mm"
"$tool" --lensinfo:$camera:fstop=5.6:focus=550
