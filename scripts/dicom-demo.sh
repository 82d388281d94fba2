#!/usr/bin/env bash
# Builds a complete DICOM-RT study with plastimatch (CT series, RT Structure Set, RT Dose),
# adds the dicompyler breast plan moved into its frame of reference with its isocentre on the
# tumour, prints what `vista info` sees and renders it to dicom_study.png.
set -euo pipefail
cd "$(dirname "$0")/.."
vista=build/firmware-host/vista
[ -x "$vista" ] || { bash scripts/setup.sh && cmake -S . -B build -G Ninja && cmake --build build; }
out=${1:-out/dicom-study}
rm -rf "$out" && mkdir -p "$out"
plastimatch synth --pattern lung --dim '112 96 60' --spacing '4.5 5 3' --origin '-250 -240 -87' \
  --lung-tumor-pos '10 0 20' --output-type short --output-dicom "$out/study" > "$out/synth.log"
data=${VISTA_DATA_DIR:-../shared/data}
if [ -f "$data/rt/dicompyler/rtplan.dcm" ]; then
  cp "$data/rt/dicompyler/rtplan.dcm" "$out/study/"
  frame=$(dcmdump +P 0020,0052 "$out"/study/image0000_*.dcm | sed 's/.*\[\(.*\)\].*/\1/')
  dcmodify -nb -m "(0020,0052)=$frame" -m '(300a,00b0)[*].(300a,0111)[0].(300a,012c)=10\0\20' \
    "$out/study/rtplan.dcm"
fi
"$vista" info "$out/study"
"$vista" render "$out/study" -o dicom_study.png
