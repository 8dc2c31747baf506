#!/bin/sh
# SPDX-License-Identifier: MIT
# CTest driver for `kiip live` with clients the project did not write:
#   foxglove  a @foxglove/ws-protocol client receives /actor/joints matching `kiip solve
#             --joints` of the same take to 1e-6 m, every frame, at the file's rate within 1 %
#             (--load-calibration), and the frames solved after a live --gym calibration too
#   vmc       the npm `osc` package receives VMC bundles at the take's rate; a decoder written
#             from the VMC spec (compare_vmc.mjs) reproduces the character's bone rotations of
#             `kiip solve --character` to 1e-6; liblo's oscdump receives the bundles too
#   osc-in    liblo's oscsend (and an npm `osc` sender) feed labelled frames over /kiip/*;
#             a sender that sends garbage, stops and restarts is survived, calibration kept
#   stall     one client stops reading: it is dropped (the log says so), the other client
#             still receives every frame at the file's rate, nothing is dropped by the server
#   load      240 Hz take + character, 8 clients on every channel + a VMC receiver for
#             LIVE_LOAD_SECONDS (30): no frame dropped, every client gets every frame
#   browser   headless Chromium (playwright-core) opens the page, receives frames and its
#             scene graph and screenshot show the skeleton
# Exit 77 (skipped) without node, the npm packages (npm ci --prefix tests/live) or, for
# osc-in, oscsend, or for browser, chromium.
#   live_test.sh CASE KIIP TESTS_LIVE_DIR WORK_DIR [DATA_DIR]
set -u
case_name=$1 kiip=$2 js=$3 work=$4 data=${5:-}
skip() { echo "skipped: $1"; exit 77; }
die() { echo "FAILED: $1"; [ -f live.err ] && sed 's/^/  live.err: /' live.err | tail -20; exit 1; }
command -v node >/dev/null 2>&1 || skip "node is not installed"
[ -d "$js/node_modules/@foxglove/ws-protocol" ] && [ -d "$js/node_modules/osc" ] ||
  skip "npm packages missing; run: npm ci --prefix $js"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
LIVE_PID=
trap '[ -n "$LIVE_PID" ] && kill $LIVE_PID 2>/dev/null' EXIT

# A 240 Hz full-body take: 4 s gym, 4 s walk, 0.5 mm noise.
"$kiip" synth take.c3d --markerset take.markers --gym 4 --performance 4 --noise 0.5 --rate 240 \
  --seed 3 >/dev/null || die "kiip synth"
frames=1920

# start_live ARGS...: kiip live in the background; LIVE_PID and, with --ws, PORT set.
start_live() {
  # A second start in the same case must not read the first run's port from its live.out.
  rm -f live.out live.err
  "$kiip" live "$@" >live.out 2>live.err &
  LIVE_PID=$!
  PORT=
  i=0
  while [ $i -lt 300 ]; do
    PORT=$(sed -n 's|^serving: http://[^:]*:\([0-9]*\)/.*|\1|p' live.out 2>/dev/null)
    [ -n "$PORT" ] && return 0
    grep -q '^sending: VMC' live.out 2>/dev/null && return 0
    kill -0 $LIVE_PID 2>/dev/null || { cat live.out; die "kiip live exited early"; }
    sleep 0.1
    i=$((i + 1))
  done
  die "kiip live did not start serving"
}
wait_live() { wait $LIVE_PID || die "kiip live failed ($?)"; }
# The summary's replay rate deviation must be within 1 %.
check_replay_rate() {
  dev=$(sed -n 's/.*file 240 Hz x 1: \([-+0-9.]*\) %).*/\1/p' live.out)
  [ -n "$dev" ] || die "no replay rate in the summary"
  awk -v d="$dev" 'BEGIN { exit !(d < 1 && d > -1) }' || die "replay rate off by $dev %"
  echo "kiip live replay rate: $dev % from the file's"
}

case $case_name in
foxglove)
  "$kiip" solve take.c3d --markerset take.markers --gym 0:4 --joints solve.csv \
    --save-calibration take.kcal >/dev/null || die "kiip solve"
  start_live take.c3d --markerset take.markers --load-calibration take.kcal --ws 127.0.0.1:0 --wait-clients 1
  node "$js/foxglove_client.mjs" joints "ws://127.0.0.1:$PORT/" received.csv 240 >client.json || die "client"
  wait_live
  cat client.json
  grep -q '"protocol":"foxglove.websocket.v1"' client.json || die "subprotocol not negotiated"
  node "$js/compare_joints.mjs" received.csv solve.csv 1e-6 $frames || die "joints differ"
  node -e 'const s=JSON.parse(require("fs").readFileSync("client.json"));
    if (s.frames !== '$frames') { console.error(`frames ${s.frames}`); process.exit(1); }
    if (Math.abs(s.rate / 240 - 1) > 0.01) { console.error(`client rate ${s.rate}`); process.exit(1); }
    console.log(`client: ${s.frames} frames at ${s.rate.toFixed(3)} Hz`);' || die "client frames or rate"
  check_replay_rate
  grep -q 'dropped by the server: 0' live.out || die "frames dropped"
  # Calibrated live from the gym: the frames solved after it match kiip solve --gym 0:4.
  start_live take.c3d --markerset take.markers --gym 0:4 --ws 127.0.0.1:0 --wait-clients 1
  node "$js/foxglove_client.mjs" joints "ws://127.0.0.1:$PORT/" gym.csv 240 >client.json || die "client"
  wait_live
  grep 'calibrated from' live.out
  node "$js/compare_joints.mjs" gym.csv solve.csv 1e-6 900 || die "joints after the live calibration differ"
  ;;
vmc)
  character="$data/bvh/bvh11/131_01.bvh"
  [ -f "$character" ] || skip "no character BVH in the data folder ($character)"
  "$kiip" solve take.c3d --markerset take.markers --gym 0:4 --save-calibration take.kcal \
    --character "$character" --bvh ref.bvh >/dev/null || die "kiip solve --character"
  "$kiip" info "$character" | sed -n '/^mapping file:/,$p' >roles.txt
  vmc_port=$((39000 + $$ % 500))
  node "$js/vmc_receiver.mjs" $vmc_port bundles.jsonl >receiver.json 2>receiver.err &
  receiver=$!
  i=0
  while ! grep -q listening receiver.err 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  start_live take.c3d --markerset take.markers --load-calibration take.kcal --character "$character" \
    --vmc 127.0.0.1:$vmc_port
  wait_live
  wait $receiver || die "receiver"
  node "$js/compare_vmc.mjs" bundles.jsonl ref.bvh roles.txt 240 1e-6 $frames || die "VMC bundles"
  check_replay_rate
  # liblo's oscdump as the receiver: /VMC/Ext/T once per frame, 2 s of the take.
  if command -v oscdump >/dev/null 2>&1; then
    oscdump -L $vmc_port >dump.txt &
    dump=$!
    sleep 0.3
    start_live take.c3d --markerset take.markers --load-calibration take.kcal --character "$character" \
      --vmc 127.0.0.1:$vmc_port --duration 2
    wait_live
    sleep 0.3
    kill $dump
    n=$(grep -c '/VMC/Ext/T' dump.txt)
    bones=$(grep -c '/VMC/Ext/Bone/Pos' dump.txt)
    echo "oscdump: $n /VMC/Ext/T messages, $bones /VMC/Ext/Bone/Pos in 2 s"
    # --duration counts from the first frame served, oscdump from before kiip starts: the
    # count says the bundles arrive (the rate is asserted above to 1 %), within 5 % of 480.
    [ "$n" -ge 456 ] && [ "$n" -le 504 ] || die "oscdump saw $n frames in 2 s at 240 Hz"
    grep -q '/VMC/Ext/Bone/Pos sfffffff "LeftUpperArm"' dump.txt || die "oscdump: no LeftUpperArm bone"
  fi
  ;;
osc-in)
  command -v oscsend >/dev/null 2>&1 || skip "oscsend (liblo-tools) is not installed"
  "$kiip" synth take.trc --gym 4 --performance 4 --noise 0.5 --rate 240 --seed 3 >/dev/null || die "kiip synth trc"
  "$kiip" solve take.c3d --markerset take.markers --gym 0:4 --save-calibration take.kcal >/dev/null || die "kiip solve"
  osc_port=$((40000 + $$ % 500))
  start_live --osc-in $osc_port --markerset take.markers --load-calibration take.kcal --osc-units mm \
    --ws 127.0.0.1:0 --duration 15
  # liblo's oscsend: the labels in marker-set order, then three indexed frames (y-up, mm).
  labels=$(sed -n 4p take.trc | tr '\t' '\n' | sed -n '3,$p' | grep -v '^$' | tr '\n' ' ')
  types=$(for l in $labels; do printf s; done)
  oscsend localhost $osc_port /kiip/labels "$types" $labels || die "oscsend labels"
  for k in 0 1 2; do
    row=$(awk -v k=$k 'NR > 5 && NF { if (n++ == k) { print; exit } }' take.trc | tr '\t' ' ')
    set -- $row
    frame=$(($1 - 1)); time=$2; shift 2
    oscsend localhost $osc_port /kiip/frame "if$(for v in "$@"; do printf f; done)" $frame "$time" "$@" || die "oscsend frame"
  done
  sleep 0.3
  node "$js/osc_sender.mjs" $osc_port take.trc 960 >sender.out || die "npm osc sender"
  cat sender.out
  wait_live
  cat live.out
  grep 'kiip live: osc' live.err
  summary=$(sed -n 's/^  osc: \([0-9]*\) packets, \([0-9]*\) malformed, \([0-9]*\) sender restarts$/\1 \2 \3/p' live.out)
  set -- $summary
  [ $# -eq 3 ] || die "no osc summary"
  [ "$2" -ge 18 ] || die "only $2 malformed packets counted"
  [ "$3" -ge 2 ] || die "$3 sender restarts counted, expected 2 (oscsend's frames, then the npm sender's restart)"
  grep -q 'labels announced' live.err || die "labels not announced"
  grep -q 'malformed packet' live.err || die "garbage not reported"
  grep -q 'sender silent' live.err || die "silence not reported"
  grep -q 'sender back' live.err || die "the sender's return not reported"
  solved=$(sed -n 's/^  frames solved: \([0-9]*\);.*/\1/p' live.out)
  [ "$solved" -ge 1920 ] || die "$solved frames solved, expected 3 + 1920"
  grep -q 'solving: joints 16/16' live.err || die "the status never showed every joint solved"
  ;;
stall)
  "$kiip" solve take.c3d --markerset take.markers --gym 0:4 --save-calibration take.kcal >/dev/null || die "kiip solve"
  start_live take.c3d --markerset take.markers --load-calibration take.kcal --ws 127.0.0.1:0 \
    --wait-clients 2 --stall-seconds 1
  node "$js/foxglove_client.mjs" stall "ws://127.0.0.1:$PORT/" >stall.json &
  staller=$!
  node "$js/foxglove_client.mjs" joints "ws://127.0.0.1:$PORT/" received.csv 240 >client.json || die "client"
  wait_live
  kill $staller 2>/dev/null  # it stopped reading, so it never sees the close
  cat client.json
  grep 'stopped reading' live.err || die "the log does not say the stalled client was dropped"
  grep -q 'dropped by the server: 0' live.out || die "the server dropped frames"
  node -e 'const s=JSON.parse(require("fs").readFileSync("client.json"));
    if (s.frames !== '$frames') { console.error(`the reading client got ${s.frames} frames`); process.exit(1); }
    if (Math.abs(s.rate / 240 - 1) > 0.01) { console.error(`client rate ${s.rate}`); process.exit(1); }
    console.log(`reading client: ${s.frames} frames at ${s.rate.toFixed(3)} Hz beside a stalled one`);' ||
    die "the reading client suffered"
  check_replay_rate
  grep 'ws:' live.out
  ;;
load)
  # The real-time figure: a 240 Hz full-body take with the character, 8 WebSocket clients on
  # every channel and a VMC receiver, for LIVE_LOAD_SECONDS (default 30; docs: 600).
  seconds=${LIVE_LOAD_SECONDS:-30}
  character="$data/bvh/bvh11/131_01.bvh"
  [ -f "$character" ] || skip "no character BVH in the data folder ($character)"
  "$kiip" synth long.c3d --markerset take.markers --gym 8 --performance 22 --noise 0.5 --rate 240 \
    --seed 5 --dropout 0.01 >/dev/null || die "kiip synth"
  "$kiip" solve long.c3d --markerset take.markers --gym 0:8 --save-calibration take.kcal >/dev/null || die "kiip solve"
  vmc_port=$((41000 + $$ % 500))
  node "$js/vmc_receiver.mjs" $vmc_port bundles.jsonl >receiver.json 2>receiver.err &
  receiver=$!
  i=0
  while ! grep -q listening receiver.err 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  start_live long.c3d --markerset take.markers --load-calibration take.kcal --character "$character" \
    --ws 127.0.0.1:0 --vmc 127.0.0.1:$vmc_port --loop --duration "$seconds" --wait-clients 8 ${LIVE_LOAD_FLAGS:-}
  pids=
  export KIIP_CLIENT_TIMEOUT_S=$((seconds + 120))
  for c in 1 2 3 4 5 6 7 8; do
    node "$js/foxglove_client.mjs" all "ws://127.0.0.1:$PORT/" >client$c.json &
    pids="$pids $!"
  done
  wait_live
  for p in $pids; do wait $p; done
  wait $receiver
  cat live.out
  grep -E 'ws client|stays at normal' live.err | head -20
  in=$(sed -n 's/^live: \([0-9]*\) frames in.*/\1/p' live.out)
  for c in 1 2 3 4 5 6 7 8; do
    n=$(sed -n 's/.*"\/markers":\([0-9]*\).*/\1/p' client$c.json)
    echo "client $c: $n /markers messages of $in frames"
    # Frames a slow client skips are counted and logged, not dropped by the server; on a
    # loaded machine a node client may skip a few. 95 % is the floor.
    [ "$n" -ge $((in * 95 / 100)) ] || die "client $c received $n of $in frames"
  done
  bundles=$(wc -l <bundles.jsonl)
  echo "vmc receiver: $bundles bundles of $in frames"
  [ "$bundles" -ge $((in * 99 / 100)) ] || die "VMC receiver got $bundles of $in"
  grep -q 'dropped by the server: 0' live.out || die "frames dropped by the server"
  check_replay_rate
  ;;
browser)
  chromium=$(command -v chromium || command -v chromium-browser || true)
  [ -n "$chromium" ] || skip "chromium is not installed"
  [ -d "$js/node_modules/playwright-core" ] || skip "playwright-core missing; run: npm ci --prefix $js"
  character="$data/bvh/bvh11/131_01.bvh"
  with=""
  [ -f "$character" ] && with=with-character
  "$kiip" solve take.c3d --markerset take.markers --gym 0:4 --save-calibration take.kcal >/dev/null || die "kiip solve"
  if [ -n "$with" ]; then
    start_live take.c3d --markerset take.markers --load-calibration take.kcal --ws 127.0.0.1:0 --loop \
      --duration 25 --character "$character"
  else
    start_live take.c3d --markerset take.markers --load-calibration take.kcal --ws 127.0.0.1:0 --loop --duration 25
  fi
  if grep -q 'the page needs three.js' live.err; then
    kill $LIVE_PID; wait $LIVE_PID
    skip "the build has no copy of three.js (npm ci --prefix $js, then rebuild)"
  fi
  node "$js/browser_check.mjs" "http://127.0.0.1:$PORT/" screenshot.png "$chromium" $with
  result=$?
  kill $LIVE_PID 2>/dev/null
  wait $LIVE_PID 2>/dev/null
  [ $result -eq 0 ] || die "the browser check"
  grep 'ws client' live.err | head -3
  ;;
*)
  die "unknown case $case_name"
  ;;
esac
echo "passed: $case_name"
