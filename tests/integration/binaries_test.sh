#!/usr/bin/env bash
# The two real binaries: they start from the shipped config, connect over loopback, stop
# cleanly on SIGINT and SIGTERM, and refuse bad configuration at start-up with exit code 2 and
# a message naming the file or command line, the key and what was expected.
set -u
bin="$1"
tests="$2"
work="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
wait_for() {  # file pattern seconds
  for _ in $(seq 1 $(( $3 * 20 ))); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.05; done
  return 1
}

port=$(( 20000 + RANDOM % 20000 ))
"$bin/ground_station" --set link.bind_address=127.0.0.1 --set link.port=$port > "$work/gs.log" 2>&1 &
gs=$!
wait_for "$work/gs.log" "listening on" 10 || fail "ground_station did not start listening"
"$bin/drone_app" --set link.port=$port --set drone.id=it-drone > "$work/drone.log" 2>&1 &
drone=$!
wait_for "$work/gs.log" "drone 'it-drone'" 10 || fail "ground_station did not see the drone's Hello"
wait_for "$work/drone.log" "connected to 127.0.0.1:$port" 10 || fail "drone_app did not connect"
wait_for "$work/drone.log" "status: link up, rtt" 10 || fail "drone_app printed no link status"

kill -INT $drone; wait $drone; rc=$?
[ $rc -eq 0 ] || fail "drone_app exited $rc on SIGINT"
wait_for "$work/gs.log" "drone session 1 lost" 10 || fail "ground_station did not notice the drone leaving"
kill -TERM $gs; wait $gs; rc=$?
[ $rc -eq 0 ] || fail "ground_station exited $rc on SIGTERM"
grep -q "stopping" "$work/gs.log" || fail "ground_station did not log its stop"

# The signed link: a key made by keygen (mode 0600), both sides signed, a drone without the key
# refused, and a key file others may read refused at start-up.
"$bin/ground_station" keygen "$work/link.key" > "$work/keygen.log" 2>&1 || fail "keygen failed"
[ "$(stat -c %a "$work/link.key")" = 600 ] || fail "keygen made a key of mode $(stat -c %a "$work/link.key")"
[ "$(stat -c %s "$work/link.key")" = 32 ] || fail "keygen made a key of $(stat -c %s "$work/link.key") bytes"
"$bin/ground_station" keygen "$work/link.key" > /dev/null 2>&1 && fail "keygen replaced an existing key"
sport=$((port + 2))
"$bin/ground_station" --key "$work/link.key" --set link.bind_address=127.0.0.1 --set link.port=$sport > "$work/gss.log" 2>&1 &
gss=$!
wait_for "$work/gss.log" "listening on" 10 || fail "the signed ground_station did not start"
grep -q "link signed with the key" "$work/gss.log" || fail "the signed ground_station did not say it signs"
"$bin/drone_app" --key "$work/link.key" --set link.port=$sport --set drone.id=signed-drone > "$work/drones.log" 2>&1 &
ds=$!
wait_for "$work/gss.log" "drone 'signed-drone'" 10 || fail "the signed drone did not get a session"
"$bin/drone_app" --set link.port=$sport --set drone.id=intruder > "$work/intruder.log" 2>&1 &
di=$!
wait_for "$work/gss.log" "dropped a Hello message: unsigned" 10 || fail "the unsigned drone's Hello was not dropped"
grep -q "link UNSIGNED" "$work/intruder.log" || fail "the unsigned drone did not warn that it is unsigned"
wait_for "$work/intruder.log" "we have no key to check them" 10 || fail "the keyless drone took the signing station's frames"
sleep 0.5
grep -q "drone 'intruder'" "$work/gss.log" && fail "the unsigned drone got a session"
kill -INT $ds $di; wait $ds $di
kill -INT $gss; wait $gss
chmod 644 "$work/link.key"
"$bin/drone_app" --key "$work/link.key" > "$work/badkey.log" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "a readable key file: drone_app exited $rc, expected 2"
grep -q "chmod 600" "$work/badkey.log" || fail "a readable key file: no advice to chmod 600"

# One rule for usage errors, whichever part of the command line is wrong: exit 2, the message,
# and a pointer to --help (CLI11 alone exits 105, 106 or 109).
for args in "ground_station --no-such-option" "ground_station serve --no-such-option" "ground_station mocap" \
            "ground_station log export" "ground_station --set" "drone_app --no-such-option" "drone_app --platform" \
            "drone_app --platform sim --autopilot-port 14540"; do
  # shellcheck disable=SC2086
  "$bin/"$args > "$work/usage.log" 2>&1; rc=$?
  [ $rc -eq 2 ] || fail "'$args' exited $rc, expected 2"
  grep -q -- "--help" "$work/usage.log" || fail "'$args' did not point to --help"
done
"$bin/ground_station" --help > /dev/null 2>&1 || fail "ground_station --help did not exit 0"
"$bin/drone_app" --version > /dev/null 2>&1 || fail "drone_app --version did not exit 0"

# serve's options are its own and its --help lists them; given after serve (with a common
# option after them too) or, as before, with no command, they take effect.
"$bin/ground_station" serve --help > "$work/serve_help.log" 2>&1 || fail "serve --help failed"
for o in --kf --video --view --no-console --port-file --record; do
  grep -q -- "$o" "$work/serve_help.log" || fail "serve --help does not list $o"
done
for spelling in "serve --record" "--record"; do
  rec="$work/rec-${spelling// /_}"
  rm -f "$work/serve.port"
  # shellcheck disable=SC2086
  "$bin/ground_station" $spelling "$rec" --port-file "$work/serve.port" --no-console \
    --set link.bind_address=127.0.0.1 --set link.port=0 > "$work/serve.log" 2>&1 &
  sv=$!
  wait_for "$work/serve.log" "listening on" 10 || fail "'ground_station $spelling DIR': did not start ($(head -c 300 "$work/serve.log"))"
  [ -s "$work/serve.port" ] || fail "'ground_station $spelling DIR': wrote no port file"
  kill -INT $sv; wait $sv; rc=$?
  [ $rc -eq 0 ] || fail "'ground_station $spelling DIR' exited $rc on SIGINT"
  ls "$rec"/ground_station-*.alog > /dev/null 2>&1 || fail "'ground_station $spelling DIR' recorded nothing in DIR"
done

# Motion capture: the mocap command prints poses from a VRPN server, in both transport modes,
# and the server's status line reports the bodies' health.
"$tests/vrpn_test_server" --body drone --body ugv --rate 100 > "$work/vrpn.log" 2>&1 &
vrpn=$!
wait_for "$work/vrpn.log" "^port " 10 || fail "the VRPN test server did not start"
vport=$(sed -n 's/^port //p' "$work/vrpn.log")
for mode in tcp udp; do
  "$bin/ground_station" mocap --server 127.0.0.1:$vport --body drone --body "ugv@0" --mode $mode --frame ned \
    > "$work/mocap_$mode.log" 2>&1 &
  m=$!
  wait_for "$work/mocap_$mode.log" "^ugv@0 .* Hz" 10 || fail "mocap ($mode) printed no ugv pose"
  sleep 1.2
  kill -INT $m; wait $m || fail "mocap ($mode) did not exit cleanly"
  grep -q "^drone@0 .*p=\[" "$work/mocap_$mode.log" || fail "mocap ($mode) printed no drone pose"
  # The test server moves the drone on a circle of radius 1 m at z = -1 m.
  awk '/^drone@0/ { gsub(/[\[\]]/, " "); for (i = 1; i <= NF; i++) if ($i ~ /^p=/) { x = $(i+1); y = $(i+2); z = $(i+3) } }
       END { r = sqrt(x * x + y * y); exit !(r > 0.95 && r < 1.05 && z > -1.01 && z < -0.99) }' "$work/mocap_$mode.log" \
    || fail "mocap ($mode) printed a pose off the test server's path"
  rate=$(grep "^drone@0" "$work/mocap_$mode.log" | tail -1 | sed -n 's/.* \([0-9.]*\) Hz.*/\1/p')
  awk -v r="$rate" 'BEGIN { exit !(r > 70 && r < 130) }' || fail "mocap ($mode) rate $rate Hz, expected about 100"
done
"$bin/ground_station" --set link.bind_address=127.0.0.1 --set link.port=$((port + 1)) \
  --set mocap.server=127.0.0.1:$vport > "$work/gs2.log" 2>&1 &
gs2=$!
wait_for "$work/gs2.log" "mocap drone ok, target ok" 10 || fail "serve's status line did not report healthy mocap bodies"
kill -INT $vrpn; wait $vrpn
wait_for "$work/gs2.log" "mocap 127.0.0.1:$vport not connected\|STALE" 10 || fail "serve did not report losing mocap"
kill -INT $gs2; wait $gs2 || fail "ground_station with mocap did not exit cleanly"

expect_config_error() {  # expected-substring command...
  local want="$1"; shift
  "$@" > "$work/err.log" 2>&1; local rc=$?
  [ $rc -eq 2 ] || fail "'$*' exited $rc, expected 2"
  grep -qF -- "$want" "$work/err.log" || { fail "'$*' did not say: $want"; cat "$work/err.log"; }
}
expect_config_error "key 'link.port': expected an integer in [0, 65535], got '70000'" \
  "$bin/ground_station" --set link.port=70000
expect_config_error "key 'link.host': expected a numeric IPv4 or IPv6 address" \
  "$bin/drone_app" --set link.host=groundstation.local
# Unsigned off loopback: refused at start-up unless --insecure, which warns.
expect_config_error "would be unsigned" "$bin/ground_station" --set link.port=$((port + 3))
expect_config_error "would be unsigned" "$bin/drone_app" --set link.host=192.0.2.1
expect_config_error "would be unsigned" "$bin/ground_station" command kill --server 192.0.2.1:5760
"$bin/ground_station" --insecure --set link.port=$((port + 3)) > "$work/gsi.log" 2>&1 &
gsi=$!
wait_for "$work/gsi.log" "listening on" 10 || fail "ground_station --insecure did not start"
grep -q "link UNSIGNED (--insecure)" "$work/gsi.log" || fail "--insecure did not warn"
kill -INT $gsi; wait $gsi

printf 'link:\n  peer_timeout_s: soon\n' > "$work/bad.yaml"
expect_config_error "$work/bad.yaml: key 'link.peer_timeout_s': expected a number" \
  "$bin/ground_station" --config "$work/bad.yaml"
printf 'links:\n  port: 1\n' > "$work/bad2.yaml"
expect_config_error "key 'links': unknown section" "$bin/ground_station" --config "$work/bad2.yaml"
expect_config_error "/no/such.yaml: cannot open" "$bin/drone_app" --config /no/such.yaml
expect_config_error "key 'mocap.frame': expected one of: ned, z_up, y_up" \
  "$bin/ground_station" mocap --body drone --frame x_up
expect_config_error "--body @3: expected NAME or NAME@SENSOR" "$bin/ground_station" mocap --body @3
# The MAVLink output: a host name, an autopilot it cannot write for, a signing key not there.
expect_config_error "key 'mavlink.output': expected empty, udp://HOST:PORT with a numeric host" \
  "$bin/ground_station" --set link.bind_address=127.0.0.1 --mavlink udp://localhost:14540
expect_config_error "or serial:///dev/DEVICE:BAUD with a baud of 9600" \
  "$bin/ground_station" --set link.bind_address=127.0.0.1 --mavlink serial:///dev/ttyUSB0:56000
expect_config_error "key 'mavlink.flavour': expected one of: px4, ardupilot, got 'inav'" \
  "$bin/ground_station" --set link.bind_address=127.0.0.1 --set mavlink.flavour=inav
expect_config_error "key 'mavlink.signing_key_file': /no/mavlink.key: No such file or directory" \
  "$bin/ground_station" --set link.bind_address=127.0.0.1 --mavlink udp://127.0.0.1:14540 \
  --set mavlink.signing_key_file=/no/mavlink.key
# The companion: its own shipped config, checked before the camera is opened; a camera that is
# not there stops the start (exit 1) with the device and why.
expect_config_error "drone_companion.yaml with the command line's --set: key 'mavlink.output': the autopilot's link" \
  "$bin/drone_app" --platform companion --set mavlink.output=
expect_config_error "key 'companion.camera_format': expected one of: uyvy, yuyv" \
  "$bin/drone_app" --platform companion --set companion.camera_format=h264
expect_config_error "key 'mocap.enabled': true with companion.pose: mocap" \
  "$bin/drone_app" --platform companion --set companion.pose=mocap
"$bin/drone_app" --platform companion --set companion.camera_device=/no/video9 \
  --set mavlink.output=udp://127.0.0.1:14540 > "$work/companion.log" 2>&1; rc=$?
[ $rc -eq 1 ] || fail "the companion without its camera exited $rc, expected 1"
grep -q "camera: /no/video9: open: No such file or directory" "$work/companion.log" ||
  fail "the companion without its camera did not say so"
# The sim platform's scenario, its overrides and its control file are checked before anything flies.
if "$bin/drone_app" --help | grep -q "sim (the simulated world)"; then
  expect_config_error "scenarios/nope.yaml: cannot open" "$bin/drone_app" --platform sim --scenario nope
  expect_config_error "key 'vehicle.plate_half_m': expected a number in [0.05, 2], got '9'" \
    "$bin/drone_app" --platform sim --set vehicle.plate_half_m=9
  printf 'vehicle:\n  segment_duration_s: [1, 2]\n  segment_speed_mps: [0.1]\n  segment_yaw_rate_rps: [0, 0]\n' \
    > "$work/route.yaml"
  expect_config_error "key 'vehicle.segment_speed_mps': expected as many speeds and yaw rates" \
    "$bin/drone_app" --platform sim --scenario "$work/route.yaml"
  expect_config_error "key 'mission.descent_rate_mps'" "$bin/drone_app" --platform sim --set mission.descent_rate_mps=0
  expect_config_error "/no/control.yaml: cannot open" "$bin/drone_app" --platform sim --control /no/control.yaml
fi
"$bin/drone_app" --no-such-option > "$work/err.log" 2>&1 && fail "an unknown option was accepted"
grep -q "no-such-option" "$work/err.log" || fail "the unknown option was not named"

if [ $failures -eq 0 ]; then echo "binaries: all checks passed"; fi
exit $failures
