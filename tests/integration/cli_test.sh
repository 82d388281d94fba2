#!/usr/bin/env bash
# End-to-end checks of the vista program: renders, point queries, and refusals of bad input.
# Usage: cli_test.sh VISTA_BINARY SOURCE_DIR CASE
set -u
vista=$1
src=$2
case_name=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

case "$case_name" in
  demo)
    "$vista" render demo -o "$tmp/demo.png" --width 160 --height 128 2>"$tmp/err" || fail "demo render: $(cat "$tmp/err")"
    [ -s "$tmp/demo.png" ] || fail "no image written"
    head -c 8 "$tmp/demo.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "not a PNG"
    grep -q "wrote" "$tmp/err" || fail "no summary line"
    ;;
  probe)
    # The analytic dose is normalised to the prescription (60 Gy) at the isocentre, inside the tumour.
    out=$("$vista" probe demo --point -52 5 5) || fail "probe failed"
    echo "$out"
    echo "$out" | grep -q "dose 60.0 Gy" || fail "isocentre dose is not 60.0 Gy"
    echo "$out" | grep -q "\[Tumour\]" || fail "isocentre not inside the tumour"
    out=$("$vista" probe demo --point 0 0 500) || fail "probe outside failed"
    echo "$out" | grep -q "outside the dose grid" || fail "point outside not reported"
    ;;
  pick)
    out=$("$vista" render demo -o "$tmp/p.png" --width 160 --height 128 --pick 80 64 2>/dev/null) || fail "pick failed"
    echo "$out"
    echo "$out" | grep -q "pick pixel (80, 64): point" || fail "no picked point"
    ;;
  bad_scene)
    printf 'title = "bad"\n[camera]\neye = [1, 2]\n' > "$tmp/bad.toml"
    "$vista" render "$tmp/bad.toml" -o "$tmp/out.png" 2>"$tmp/err"
    rc=$?
    cat "$tmp/err"
    [ $rc -eq 2 ] || fail "exit code $rc, expected 2"
    grep -q "bad.toml:3:7: field 'camera.eye'" "$tmp/err" || fail "error does not name file:line:column and field"
    [ ! -e "$tmp/out.png" ] || fail "an image was written from a bad scene"
    printf '[anatomy]\nsource = "raw_slices"\npath = "nowhere"\ncount = 3\nwidth = 4\nheight = 4\n' > "$tmp/bad2.toml"
    "$vista" render "$tmp/bad2.toml" -o "$tmp/out.png" 2>"$tmp/err"
    [ $? -eq 2 ] || fail "missing slices accepted"
    grep -q "nowhere/1: cannot open slice file" "$tmp/err" || fail "missing slice not named: $(cat "$tmp/err")"
    [ ! -e "$tmp/out.png" ] || fail "an image was written from a half-read scene"
    ;;
  cthead)
    "$vista" render "$src/scenes/cthead.toml" -o "$tmp/ct.png" --width 160 --height 128 2>"$tmp/err"
    rc=$?
    if [ $rc -ne 0 ] && grep -q "shared data directory was not found" "$tmp/err"; then
      echo "SKIP: shared data not found (set VISTA_DATA_DIR)"; exit 77
    fi
    [ $rc -eq 0 ] || fail "cthead render: $(cat "$tmp/err")"
    [ -s "$tmp/ct.png" ] || fail "no image"
    ;;
  stereo)
    sed -e 's/^fov_deg = 32/fov_deg = 32\nipd_mm = 64\nconvergence_mm = 640/' "$src/scenes/demo.toml" > "$tmp/stereo.toml"
    "$vista" render "$tmp/stereo.toml" -o "$tmp/s.png" --width 80 --height 64 2>"$tmp/err" || fail "stereo: $(cat "$tmp/err")"
    grep -q "(160x64, stereo left|right)" "$tmp/err" || fail "no side-by-side pair: $(cat "$tmp/err")"
    ;;
  adaptive)
    "$vista" render demo -o "$tmp/a.png" --width 160 --height 128 --start-spacing 16 \
      --test-mode pattern 2>"$tmp/err" || fail "adaptive render: $(cat "$tmp/err")"
    rays=$(sed -n 's/.* \([0-9]*\) rays$/\1/p' "$tmp/err")
    [ -n "$rays" ] || fail "no ray count: $(cat "$tmp/err")"
    [ "$rays" -gt 99 ] && [ "$rays" -lt $((160 * 128)) ] || fail "adaptive cast $rays rays"
    "$vista" render demo -o "$tmp/b.png" --width 80 --height 64 --start-spacing 8 --filter lanczos 2>"$tmp/err"
    [ $? -eq 2 ] || fail "unknown filter accepted"
    grep -q "unknown filter 'lanczos'" "$tmp/err" || fail "bad filter not named: $(cat "$tmp/err")"
    [ ! -e "$tmp/b.png" ] || fail "an image was written with a bad filter"
    ;;
  progressive)
    out=$("$vista" progressive demo --moving 2 --still 12 --width 80 --height 64 --output-prefix "$tmp/") \
      || fail "progressive failed"
    echo "$out"
    echo "$out" | grep -Eq "^ +1  moving +4 " || fail "no coarse moving frame"
    echo "$out" | grep -Eq "^ +2  refining +2 " || fail "no refinement to spacing 2"
    echo "$out" | grep -q "(cine 6)" || fail "cine loop not built"
    echo "$out" | grep -q "show cine 0" || fail "cine loop not played"
    for k in 0 1 2 3 4 5 6; do [ -s "$tmp/cine$k.png" ] || fail "cine frame $k not written"; done
    ;;
  view)
    # SDL's dummy video driver: a real window loop with no display server.
    SDL_VIDEODRIVER=dummy "$vista" view demo --width 160 --height 128 --max-frames 25 2>"$tmp/err" \
      || fail "view: $(cat "$tmp/err")"
    cat "$tmp/err"
    grep -q "view: 25 frames shown, 9 rendered" "$tmp/err" || fail "coarse, 2 refinements and 7 cine frames expected"
    grep -q "phase cine" "$tmp/err" || fail "did not reach the cine loop"
    ;;
  bench)
    out=$("$vista" bench demo --table --frames 1 --width 96 --height 64) || fail "bench table failed"
    echo "$out"
    rows=$(echo "$out" | grep -c "^| \(isosurface\|shaded DVR\|MIP\) |")
    [ "$rows" -eq 12 ] || fail "expected 12 rows (3 modes x 4 frame kinds), got $rows"
    echo "$out" | grep -q "| isosurface | coarsest (moving, 16 only) | " || fail "no coarsest row"
    # The orbit with counters: the rays counted equal the rays the renderer reports, and no
    # more rays enter the volume than are cast.
    out=$("$vista" bench demo --orbit 2 --stats --width 64 --height 48) || fail "bench orbit failed"
    echo "$out"
    timed=$(echo "$out" | grep "^| isosurface | [0-9.]* |" | awk -F'|' '{gsub(/ /,"",$6); print $6}')
    counted=$(echo "$out" | grep "^| isosurface | every pixel |" | awk -F'|' '{gsub(/ /,"",$4); print $4}')
    entering=$(echo "$out" | grep "^| isosurface | every pixel |" | awk -F'|' '{gsub(/ /,"",$5); print $5}')
    [ -n "$timed" ] && [ "$timed" = "$counted" ] || fail "rays timed ($timed) and counted ($counted) differ"
    [ "$entering" -gt 0 ] && [ "$entering" -le "$counted" ] || fail "entering $entering of $counted"
    # One mode only, on the MIP walk made for anatomy and on the general walk: the same rays,
    # and the general walk solves the cubic of every cell it reads, the MIP walk fewer.
    cubics() {  # args of vista bench; prints the MIP row's cubics solved
      "$vista" bench demo --orbit 2 --stats --width 64 --height 48 --mode mip "$@" >"$tmp/mip" ||
        fail "bench --mode mip $* failed"
      [ "$(grep -c "^| \(isosurface\|shaded DVR\|MIP\) |" "$tmp/mip")" -eq 2 ] ||
        fail "--mode mip printed other modes: $(cat "$tmp/mip")"
      grep "^| MIP | every pixel |" "$tmp/mip" | awk -F'|' '{gsub(/ /,"",$10); print $10}'
    }
    fast=$(cubics)
    general=$(cubics --general)
    grep -q -- "--general" "$tmp/mip" || fail "the general run does not say so"
    [ "$fast" -gt 0 ] && [ "$fast" -lt "$general" ] || fail "MIP cubics: variant $fast, general $general"
    ;;
  info)
    # The dicompyler plan and structures as a physicist would check them.
    data=${VISTA_DATA_DIR:-$src/../shared/data}
    [ -d "$data/rt/dicompyler" ] || { echo "SKIP: shared data not found (set VISTA_DATA_DIR)"; exit 77; }
    out=$("$vista" info "$data/rt/dicompyler" 2>"$tmp/err") || fail "info failed: $(cat "$tmp/err")"
    echo "$out"
    echo "$out" | grep -q "RT Structure Set rtss.dcm .*: 10 ROIs" || fail "not 10 ROIs"
    echo "$out" | grep -q "Heart .* cm3" || fail "no Heart volume"
    echo "$out" | grep -q "RT Plan rtplan.dcm .*: 4 beams" || fail "not 4 beams"
    echo "$out" | grep -q "gantry 327.0, collimator 0.0, couch 0.0, SAD 1000 mm" || fail "beam 1 angles"
    echo "$out" | grep -q "field X 9.0 .. 70.0, Y -40.0 .. 40.0 mm" || fail "beam 1 jaws"
    echo "$out" | grep -q "60-pair MLCX" || fail "no MLC"
    echo "$out" | grep -q "512 x 512 x 1 voxels, spacing 1.074 x 1.074 x 3 mm, axial" || fail "CT slice"
    # A file that is not there, and a MetaImage with its per-frame fields.
    "$vista" info "$tmp/none" 2>"$tmp/err"; [ $? -eq 2 ] || fail "missing path not refused"
    grep -q "no such file or directory" "$tmp/err" || fail "missing path not named"
    out=$("$vista" info "$data/us/SpinePhantomFreehand.igs.mha") || fail "info on a sequence"
    echo "$out" | grep -q "820 x 616 x 21 voxels" || fail "sequence size"
    echo "$out" | grep -q "21 frames with per-frame fields:.*ProbeToTrackerTransform" || fail "frames"
    ;;
  dicom)
    # A study plastimatch writes: rendered with its structures and dose, and probed in place.
    command -v plastimatch > /dev/null || { echo "SKIP: plastimatch not installed"; exit 77; }
    (cd "$tmp" && plastimatch synth --pattern lung --dim '56 48 30' --spacing '9 10 6' \
      --origin '-250 -240 -87' --lung-tumor-pos '10 0 20' --output-type short \
      --output-dicom study > synth.log 2>&1) || fail "plastimatch synth: $(cat "$tmp/synth.log")"
    "$vista" render "$tmp/study" -o "$tmp/study.png" --width 160 --height 128 2>"$tmp/err" ||
      fail "render of the study: $(cat "$tmp/err")"
    cat "$tmp/err"
    [ -s "$tmp/study.png" ] || fail "no image"
    grep -q "structures: rasterising Tumor" "$tmp/err" || fail "tumour not rasterised"
    grep -q "dose: reading dose_" "$tmp/err" || fail "RT Dose not read"
    out=$("$vista" probe "$tmp/study" --point 10 0 20 2>/dev/null) || fail "probe failed"
    echo "$out"
    echo "$out" | grep -q "\[Tumor\]" || fail "the tumour is not where plastimatch put it"
    echo "$out" | grep -q "dose 15.0 Gy" || fail "the dose there is not plastimatch's 15 Gy"
    if command -v dcmodify > /dev/null; then
      # The dicompyler plan moved into this study's frame, its isocentre on the tumour: its
      # beams are drawn. A contour moved off the grid is named.
      data=${VISTA_DATA_DIR:-$src/../shared/data}
      if [ -f "$data/rt/dicompyler/rtplan.dcm" ]; then
        cp "$data/rt/dicompyler/rtplan.dcm" "$tmp/study/"
        frame=$(dcmdump +P 0020,0052 "$tmp"/study/image0000_*.dcm | sed 's/.*\[\(.*\)\].*/\1/')
        dcmodify -nb -m "(0020,0052)=$frame" -m '(300a,00b0)[*].(300a,0111)[0].(300a,012c)=10\0\20' \
          "$tmp/study/rtplan.dcm" > /dev/null 2>&1 || fail "dcmodify of the plan"
      fi
      dcmodify -nb -m '(3006,0039)[1].(3006,0040)[0].(3006,0046)=3' \
        -m '(3006,0039)[1].(3006,0040)[0].(3006,0050)=500\500\3\510\500\3\510\510\3' \
        "$tmp"/study/rtss_*.dcm > /dev/null 2>&1 || fail "dcmodify of the structures"
      "$vista" render "$tmp/study" -o "$tmp/s1.png" --width 64 --height 64 2>"$tmp/err" || fail "render: $(cat "$tmp/err")"
      cat "$tmp/err"
      if [ -f "$tmp/study/rtplan.dcm" ]; then
        grep -q "beams: 4 from rtplan.dcm" "$tmp/err" || fail "the plan's beams were not added"
      fi
      grep -q "ROIContourSequence\[1\] > ContourSequence\[0\] (Tumor) lies outside the image grid" "$tmp/err" ||
        fail "a contour off the grid was not named"
      # A structure set that claims another frame of reference is reported and not shown.
      dcmodify -nb -m '(3006,0010)[0].(0020,0052)=1.2.3' "$tmp"/study/rtss_*.dcm > /dev/null 2>&1
      "$vista" render "$tmp/study" -o "$tmp/s2.png" --width 64 --height 64 2>"$tmp/err" || fail "render: $(cat "$tmp/err")"
      grep -q "frame of reference 1.2.3 is not the image series'" "$tmp/err" || fail "mismatch not reported"
      grep -q "not shown (frame of reference differs)" "$tmp/err" || fail "mismatched structures shown"
    fi
    ;;
  volume_file)
    # plastimatch's MetaImage and NRRD copies of one CT, each named by a scene.
    command -v plastimatch > /dev/null || { echo "SKIP: plastimatch not installed"; exit 77; }
    (cd "$tmp" && plastimatch synth --pattern lung --dim '56 48 30' --spacing '9 10 6' \
      --origin '-250 -240 -87' --lung-tumor-pos '10 0 20' --output-type short --output ct.mha \
      > synth.log 2>&1 && plastimatch convert --input ct.mha --output-img ct.nrrd >> synth.log 2>&1) ||
      fail "plastimatch: $(cat "$tmp/synth.log")"
    for f in ct.mha ct.nrrd; do
      printf '[anatomy]\nsource = "volume_file"\npath = "%s"\n[[anatomy.surface]]\nvalue = -500\n[camera]\neye = [0, -900, 0]\n' \
        "$f" > "$tmp/scene.toml"
      "$vista" render "$tmp/scene.toml" -o "$tmp/v.png" --width 64 --height 64 2>"$tmp/err" || fail "$f: $(cat "$tmp/err")"
      out=$("$vista" probe "$tmp/scene.toml" --point 10 0 20 2>/dev/null) || fail "probe $f"
      echo "$f: $out"
      echo "$out" | grep -q "anatomy value 0," || fail "$f: the tumour is not soft tissue (0 HU)"
      out=$("$vista" probe "$tmp/scene.toml" --point -240 -230 0 2>/dev/null) || fail "probe $f"
      echo "$out" | grep -q "anatomy value -1000," || fail "$f: the corner is not air"
    done
    printf '[anatomy]\nsource = "volume_file"\npath = "ct.raw"\n' > "$tmp/bad.toml"
    "$vista" render "$tmp/bad.toml" -o "$tmp/b.png" 2>"$tmp/err"; [ $? -eq 2 ] || fail "a .raw volume was accepted"
    grep -q "unknown volume format '.raw'" "$tmp/err" || fail "no clear error for .raw: $(cat "$tmp/err")"
    ;;
  commission)
    # The re-runnable fitting step: the measured 6 MV data in, the agreement table and a
    # machine file out.
    data=${VISTA_DATA_DIR:-$src/../shared/data}
    [ -d "$data/dose" ] || { echo "SKIP: shared data not found (set VISTA_DATA_DIR)"; exit 77; }
    out=$("$vista" commission --data "$data/dose" -o "$tmp/m.toml" 2>"$tmp/err") || fail "commission: $(cat "$tmp/err")"
    echo "$out"
    [ "$(echo "$out" | grep -c '^| \(PDD\|profile\)')" -eq 18 ] || fail "expected 18 curves"
    grep -q "^gy_per_mu = " "$tmp/m.toml" || fail "no calibration in the machine file"
    grep -q "^commissioned_from = " "$tmp/m.toml" || fail "no provenance in the machine file"
    "$vista" commission --data "$tmp/nowhere" 2>"$tmp/err"; [ $? -eq 2 ] || fail "missing data not refused"
    grep -q "nowhere/elekta_6MV_ssd90_pdd.csv: cannot open" "$tmp/err" || fail "missing data not named"
    ;;
  dose)
    # The dicompyler plan on a plastimatch CT: computed offline to a MetaImage in Gy, and read
    # back by vista info; a plan in another frame of reference is refused.
    command -v plastimatch > /dev/null && command -v dcmodify > /dev/null ||
      { echo "SKIP: plastimatch and dcmodify (dcmtk) not installed"; exit 77; }
    data=${VISTA_DATA_DIR:-$src/../shared/data}
    [ -f "$data/rt/dicompyler/rtplan.dcm" ] || { echo "SKIP: shared data not found"; exit 77; }
    (cd "$tmp" && plastimatch synth --pattern lung --dim '56 48 30' --spacing '9 10 6' \
      --origin '-250 -240 -87' --lung-tumor-pos '10 0 20' --output-type short \
      --output-dicom study > synth.log 2>&1) || fail "plastimatch synth"
    cp "$data/rt/dicompyler/rtplan.dcm" "$tmp/plan.dcm"
    "$vista" dose --ct "$tmp/study" --plan "$tmp/plan.dcm" -o "$tmp/d.mha" 2>"$tmp/err"; rc=$?
    [ $rc -eq 2 ] || fail "a plan in another frame of reference was used (rc $rc)"
    grep -q "is not the CT's" "$tmp/err" || fail "frame mismatch not explained: $(cat "$tmp/err")"
    frame=$(dcmdump +P 0020,0052 "$tmp"/study/image0000_*.dcm | sed 's/.*\[\(.*\)\].*/\1/')
    dcmodify -nb -m "(0020,0052)=$frame" -m '(300a,00b0)[*].(300a,0111)[0].(300a,012c)=10\0\20' \
      "$tmp/plan.dcm" > /dev/null 2>&1 || fail "dcmodify"
    # Two of its beams are 10 MV and only a 6 MV machine is commissioned: refused, not
    # computed with the wrong energy's kernels.
    "$vista" dose --ct "$tmp/study" --plan "$tmp/plan.dcm" -o "$tmp/d.mha" 2>"$tmp/err"; rc=$?
    [ $rc -eq 2 ] || fail "a 10 MV beam was computed with the 6 MV machine (rc $rc)"
    grep -q "beam '3 RAO' is 10 MV; the machine files are for 6 MV; add a machine file" "$tmp/err" ||
      fail "energy refusal not explained: $(cat "$tmp/err")"
    [ ! -e "$tmp/d.mha" ] || fail "a dose was written for a refused plan"
    dcmodify -nb -m '(300a,00b0)[*].(300a,0111)[0].(300a,0114)=6' "$tmp/plan.dcm" > /dev/null 2>&1 ||
      fail "dcmodify of the energies"
    out=$("$vista" dose --ct "$tmp/study" --plan "$tmp/plan.dcm" -o "$tmp/d.mha" --spacing 10 \
      --first-control-point 2>"$tmp/err") || fail "dose: $(cat "$tmp/err")"
    echo "$out"
    echo "$out" | grep -q "wrote $tmp/d.mha: maximum [0-9.]* Gy" || fail "no summary"
    out=$("$vista" info "$tmp/d.mha") || fail "info on the dose"
    echo "$out"
    echo "$out" | grep -q "50 x 48 x 18 voxels, spacing 10 x 10 x 10 mm" || fail "dose grid not as asked"
    ;;
  engine_scene)
    # A scene whose dose comes from the dose engine started on loopback, over the NIU link.
    "$vista" render "$src/scenes/engine_demo.toml" -o "$tmp/e.png" --width 160 --height 128 \
      2>"$tmp/err" || fail "engine scene: $(cat "$tmp/err")"
    cat "$tmp/err"
    grep -q "dose: revision 1 streamed from 127.0.0.1:[0-9]* as u16 voxels: 81 slabs" "$tmp/err" ||
      fail "no streamed revision"
    [ -s "$tmp/e.png" ] || fail "no image"
    ;;
  dose_link)
    # vista-dosed as its own process; a scene reaches it with source = "link".
    dosed="$(dirname "$vista")/vista-dosed"
    "$dosed" --listen 127.0.0.1:0 --threads 2 > "$tmp/dosed.out" 2> "$tmp/dosed.err" &
    pid=$!
    for _ in $(seq 600); do grep -q "listening on" "$tmp/dosed.out" && break; sleep 0.1; done
    port=$(sed -n 's/.*listening on 127.0.0.1:\([0-9]*\),.*/\1/p' "$tmp/dosed.out")
    [ -n "$port" ] || { kill $pid; fail "vista-dosed did not start: $(cat "$tmp/dosed.err")"; }
    sed "s/^source = \"engine\".*/source = \"link\"\naddress = \"127.0.0.1:$port\"/" \
      "$src/scenes/engine_demo.toml" > "$tmp/link.toml"
    "$vista" render "$tmp/link.toml" -o "$tmp/l.png" --width 160 --height 128 2>"$tmp/err" ||
      { kill $pid; fail "link scene: $(cat "$tmp/err")"; }
    grep -q "revision 1 streamed from 127.0.0.1:$port as u16" "$tmp/err" ||
      { kill $pid; fail "no revision over the link: $(cat "$tmp/err")"; }
    out=$("$vista" probe "$tmp/link.toml" --point -52 5 5 2>/dev/null)
    echo "$out"
    gy=$(echo "$out" | sed -n 's/.*dose \([0-9.]*\) Gy.*/\1/p')
    awk -v g="${gy:-0}" 'BEGIN { exit !(g > 1.0 && g < 4.0) }' ||
      { kill $pid; fail "isocentre dose $gy Gy is not the 3 x 100 MU expected (1-4 Gy)"; }
    kill -TERM $pid
    wait $pid
    rc=$?
    cat "$tmp/dosed.out"
    [ $rc -eq 0 ] || fail "vista-dosed exit code $rc after SIGTERM"
    grep -q "stopped; 1 revisions" "$tmp/dosed.out" || fail "no stop summary"
    # Nothing listening: a clear error, no image.
    sed "s/^address = .*/address = \"127.0.0.1:1\"\nwait = 1/" "$tmp/link.toml" > "$tmp/none.toml"
    "$vista" render "$tmp/none.toml" -o "$tmp/n.png" 2>"$tmp/err"
    rc=$?
    [ $rc -eq 2 ] || fail "exit code $rc with no engine, expected 2"
    grep -q "no complete dose revision from 127.0.0.1:1 within 1 s" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
    [ ! -e "$tmp/n.png" ] || fail "an image was written without a dose"
    ;;
  devices)
    # No hardware on a build machine: every section says so, and the prober table is listed.
    "$vista" devices > "$tmp/out" 2>"$tmp/err" || fail "vista devices failed: $(cat "$tmp/err")"
    cat "$tmp/out"
    grep -q "^HID devices (hidraw):" "$tmp/out" || fail "no hidraw section"
    grep -q "^USB HID interfaces (libusb):" "$tmp/out" || fail "no libusb section"
    grep -q "^V4L2 capture devices:" "$tmp/out" || fail "no V4L2 section"
    grep -q "046d:c215  joystick .*Logitech Extreme 3D Pro" "$tmp/out" || fail "prober table missing the Extreme 3D Pro"
    # Recording: nothing named, and a device that is not there, are clear errors with no files.
    "$vista" record -o "$tmp/rec" --seconds 0.2 2>"$tmp/err"
    rc=$?
    [ $rc -eq 2 ] || fail "record with nothing: exit code $rc, expected 2"
    grep -q "nothing to record: give --hid and/or --video" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
    "$vista" record -o "$tmp/rec" --hid /dev/hidraw-none --seconds 0.2 2>"$tmp/err"
    rc=$?
    [ $rc -eq 2 ] || fail "record of a missing device: exit code $rc, expected 2"
    grep -q "/dev/hidraw-none" "$tmp/err" || fail "the error does not name the device: $(cat "$tmp/err")"
    "$vista" record -o "$tmp/rec" --video /dev/video-none --seconds 0.2 2>"$tmp/err"
    grep -q "/dev/video-none: cannot open" "$tmp/err" || fail "the error does not name the video node: $(cat "$tmp/err")"
    [ ! -e "$tmp/rec" ] || fail "files were written without a recording"
    ;;
  run)
    # The default session with no hardware, headless: frames to a folder and a video, then the
    # summary with latency percentiles.
    (cd "$tmp" && DISPLAY= WAYLAND_DISPLAY= "$vista" run --headless --seconds 6 --width 320 --height 160 \
        --video "$tmp/s.y4m" --frames-dir "$tmp/frames" --quiet > "$tmp/out" 2>"$tmp/err") \
        || fail "vista run failed: $(cat "$tmp/err")"
    cat "$tmp/out"
    frames=$(ls "$tmp/frames" | grep -c '^frame_[0-9]*\.png$')
    [ "$frames" -ge 10 ] || fail "only $frames frames written"
    # Presentation never waits for a sink: on a busy machine the writer may drop frames, and the
    # summary says how many; every frame is written or dropped, to all sinks alike.
    shown=$(sed -n 's/^session: \([0-9]*\) frames.*/\1/p' "$tmp/out")
    written=$(sed -n 's/^  sinks: \([0-9]*\) frames written, \([0-9]*\) dropped.*/\1/p' "$tmp/out")
    dropped=$(sed -n 's/^  sinks: \([0-9]*\) frames written, \([0-9]*\) dropped.*/\2/p' "$tmp/out")
    [ -n "$shown" ] && [ -n "$written" ] && [ -n "$dropped" ] || fail "no session or sinks line"
    [ "$frames" -eq "$written" ] || fail "$frames PNGs, but the summary says $written written"
    [ $((written + dropped)) -eq "$shown" ] || fail "$written written + $dropped dropped is not the $shown frames shown"
    head -c 10 "$tmp/s.y4m" | grep -q "YUV4MPEG2" || fail "no Y4M video"
    grep -q "head motion-to-photon  *p50" "$tmp/out" || fail "no head motion-to-photon percentiles"
    grep -q "joystick-to-photon  *p50" "$tmp/out" || fail "no joystick-to-photon percentiles"
    grep -Eq "dose: [1-9][0-9]* revisions shown, [1-9][0-9]* beam edits sent" "$tmp/out" || fail "the joystick did not steer the dose"
    # A scene without devices cannot end headless on its own; a bad stereo mode is named.
    "$vista" run demo --headless --frames-dir "$tmp/x" 2>"$tmp/err"
    [ $? -eq 2 ] || fail "an endless headless session was accepted"
    grep -q "needs --seconds or --frames" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
    "$vista" run --headless --stereo wobble --seconds 1 2>"$tmp/err"
    [ $? -eq 2 ] || fail "a bad --stereo was accepted"
    grep -q "\-\-stereo" "$tmp/err" || fail "the error does not name --stereo: $(cat "$tmp/err")"
    ;;
  recon)
    # The PLUS sample sweep with its PLUS configuration: the grid is reported, the volume is
    # written and read back by vista info with the same size; a configuration without a
    # VolumeReconstruction element is refused by name.
    data=${VISTA_DATA_DIR:-$src/../shared/data}
    [ -f "$data/us/SpinePhantomFreehand.igs.mha" ] || { echo "SKIP: shared data not found"; exit 77; }
    "$vista" recon "$data/us/SpinePhantomFreehand.igs.mha" \
      --config "$data/us/PlusDeviceSet_SpinePhantomFreehandReconstructionOnly.xml" \
      --method nearest --threads 2 -o "$tmp/spine.mha" > "$tmp/out" 2>"$tmp/err" \
      || fail "vista recon failed: $(cat "$tmp/err")"
    cat "$tmp/out"
    grep -q "nearest interpolation, mean compounding" "$tmp/out" || fail "options not reported"
    grep -q "frames pasted 21, skipped: invalid 0" "$tmp/out" || fail "not every frame pasted"
    dims=$(sed -n 's/^grid: .* \([0-9]*\) x \([0-9]*\) x \([0-9]*\) voxels.*/\1 x \2 x \3/p' "$tmp/out")
    [ -n "$dims" ] || fail "no grid line"
    "$vista" info "$tmp/spine.mha" > "$tmp/info" || fail "vista info cannot read the volume"
    grep -q "$dims voxels, spacing 0.5 x 0.5 x 0.5 mm" "$tmp/info" || fail "read back: $(cat "$tmp/info")"
    grep -q "frame 21 of 21" "$tmp/err" || fail "no progress shown"
    printf '<PlusConfiguration>\n<CoordinateDefinitions/>\n</PlusConfiguration>\n' > "$tmp/empty.xml"
    "$vista" recon "$data/us/SpinePhantomFreehand.igs.mha" --config "$tmp/empty.xml" \
      -o "$tmp/x.mha" 2>"$tmp/err" > /dev/null
    [ $? -eq 2 ] || fail "a configuration without VolumeReconstruction was accepted"
    grep -q "no VolumeReconstruction" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
    # The spine sweep is no flat-target recording: temporal calibration refuses it by name.
    "$vista" recon "$data/us/SpinePhantomFreehand.igs.mha" --estimate-lag --quiet \
      --config "$data/us/PlusDeviceSet_SpinePhantomFreehandReconstructionOnly.xml" \
      -o "$tmp/x.mha" 2>"$tmp/err" > /dev/null
    [ $? -eq 2 ] || fail "temporal calibration accepted a sweep that is no flat target"
    grep -q "temporal calibration failed: .*correlate only" "$tmp/err" || fail "unclear: $(cat "$tmp/err")"
    # The scene naming the sweep, as a still (reconstructed at load) and as a live session.
    (cd "$tmp" && "$vista" render "$src/scenes/spine_ultrasound.toml" -o still.png --width 160 \
      --height 120 > /dev/null 2>"$tmp/err") || fail "render: $(cat "$tmp/err")"
    [ -s "$tmp/still.png" ] || fail "no still picture"
    # Drawn by its own transfer function: a picture, and not the isosurface's.
    (cd "$tmp" && "$vista" render "$src/scenes/spine_ultrasound_dvr.toml" -o dvr.png --width 160 \
      --height 120 > /dev/null 2>"$tmp/err") || fail "render (DVR): $(cat "$tmp/err")"
    [ -s "$tmp/dvr.png" ] || fail "no DVR picture"
    cmp -s "$tmp/still.png" "$tmp/dvr.png" && fail "the DVR picture is the isosurface's"
    (cd "$tmp" && DISPLAY= WAYLAND_DISPLAY= "$vista" run "$src/scenes/spine_ultrasound.toml" \
      --headless --width 160 --height 120 --frames-dir live --quiet > "$tmp/out" 2>"$tmp/err") \
      || fail "vista run: $(cat "$tmp/err")"
    cat "$tmp/out"
    # Every frame is captured; each is pasted unless the machine is too slow to keep up (a
    # sanitizer build), when it is dropped and counted.
    line=$(grep "ultrasound: 21 frames captured" "$tmp/out") || fail "not every frame was captured"
    dropped=$(echo "$line" | sed 's/.*(\([0-9]*\) dropped waiting), \([0-9]*\) pasted.*/\1/')
    pasted=$(echo "$line" | sed 's/.*(\([0-9]*\) dropped waiting), \([0-9]*\) pasted.*/\2/')
    [ $((dropped + pasted)) -eq 21 ] && [ "$pasted" -ge 5 ] || fail "frames lost: $line"
    [ "$(ls "$tmp/live" | grep -c '^frame_')" -ge 5 ] || fail "too few live frames"
    ;;
  plus_replay)
    # The spine sweep played as a PlusServer streams it (vista plus-replay) into a scene with a
    # plus source: the session connects, reconstructs every frame and the replay ends.
    data=${VISTA_DATA_DIR:-$src/../shared/data}
    [ -f "$data/us/SpinePhantomFreehand.igs.mha" ] || { echo "SKIP: shared data not found"; exit 77; }
    "$vista" plus-replay "$data/us/SpinePhantomFreehand.igs.mha" --listen 127.0.0.1:0 --once \
      --config "$data/us/PlusDeviceSet_SpinePhantomFreehandReconstructionOnly.xml" \
      > "$tmp/replay.out" 2>"$tmp/replay.err" &
    pid=$!
    for _ in $(seq 100); do grep -q " on 127.0.0.1:" "$tmp/replay.out" && break; sleep 0.1; done
    port=$(sed -n 's/.* on 127.0.0.1:\([0-9]*\) as .*/\1/p' "$tmp/replay.out")
    [ -n "$port" ] || { kill $pid; fail "plus-replay did not start: $(cat "$tmp/replay.err")"; }
    sed -e "s|^server = .*|server = \"127.0.0.1:$port\"|" \
        -e "s|^config = \"@data/|config = \"$data/|" \
      "$src/scenes/spine_ultrasound_plus.toml" > "$tmp/plus.toml"
    (cd "$tmp" && DISPLAY= WAYLAND_DISPLAY= "$vista" run "$tmp/plus.toml" --headless \
      --width 160 --height 120 --seconds 6 --frames-dir live > "$tmp/out" 2>"$tmp/err") \
      || { kill $pid; fail "vista run: $(cat "$tmp/err")"; }
    wait $pid || fail "plus-replay failed: $(cat "$tmp/replay.err")"
    cat "$tmp/out" "$tmp/replay.out"
    grep -q "connected to the PlusServer at 127.0.0.1:$port" "$tmp/err" || fail "no connection: $(cat "$tmp/err")"
    grep -q "plus-replay: 21 frames sent to 1 client" "$tmp/replay.out" || fail "the replay did not finish"
    # One connection, dropped as the replay ended: the replay closes its listener before the
    # client's socket, and the client waits before it tries again.
    grep -q "PlusServer 127.0.0.1:$port: connected 1 times, dropped 1; 21 IMAGEs, 0 TRANSFORMs; skipped 0 of another format" "$tmp/out" \
      || fail "no link summary: $(cat "$tmp/out")"
    line=$(grep "ultrasound: 21 frames captured" "$tmp/out") || fail "not every frame arrived"
    dropped=$(echo "$line" | sed 's/.*(\([0-9]*\) dropped waiting), \([0-9]*\) pasted.*/\1/')
    pasted=$(echo "$line" | sed 's/.*(\([0-9]*\) dropped waiting), \([0-9]*\) pasted.*/\2/')
    [ $((dropped + pasted)) -eq 21 ] && [ "$pasted" -ge 5 ] || fail "frames lost: $line"
    # A scene naming a plus source without a server is refused by name.
    sed '/^server = /d' "$tmp/plus.toml" > "$tmp/noserver.toml"
    "$vista" run "$tmp/noserver.toml" --headless --seconds 1 2>"$tmp/err" > /dev/null
    [ $? -eq 2 ] || fail "a plus source without a server was accepted"
    grep -q "ultrasound.server" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
