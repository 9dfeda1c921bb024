#!/usr/bin/env bash
# Every binary, given bad flags and bad files, ends with a message and exit code 2 (usage or
# config) or 1 (a runtime failure such as an unreadable file), never an abort, a signal, a
# hang or exit 0 (issue 14: std::bad_alloc, filesystem_error and CLI11's INI reader used to
# let some through). Each case fails before any DDS participant is created, so nothing is
# sent anywhere.
# Usage: bad_input_sweep.sh --bin-dir DIR
set -uo pipefail

bin=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin=$2; shift 2 ;;
    *) echo "bad_input_sweep: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin ]] || { echo "bad_input_sweep: --bin-dir is required" >&2; exit 2; }
bin=$(cd "$bin" && pwd)
# shellcheck source=tests/deploy/domain_lease.sh
source "$(dirname "$0")/domain_lease.sh"
lease_domain || exit 1

work=$(mktemp -d /tmp/col-bad-input.XXXXXX)
trap 'rm -rf "$work"' EXIT
printf 'variant = "col"\nreward_scale = [0.01\n' > "$work/unclosed-array.toml"
printf 'env = "lunar-lander-continuous\n' > "$work/unclosed-quote.toml"
printf 'actor_hidden = [100000, 100000]\n' > "$work/huge-network.toml"
printf 'no_such_key = 3\n' > "$work/unknown-key.toml"
printf 'env_steps = "many"\n' > "$work/wrong-type.toml"
# Junk that starts with a size prefix past the end of the file, so it never parses as a
# header: random bytes alone parse as one in about 1 file in 150 (a first byte 0 is an
# empty header, format ''), which is exit 2 rather than 1, and the sweep failed now and then.
{ printf '\377\377\377\377\017'; head -c 4091 /dev/urandom; } > "$work/garbage.pb"
# A real demonstration file with 4 bytes in its middle inverted: every record of a
# col.demos.v2 file carries a checksum, so the loader refuses it (it used to load).
if ! "$bin/col-env" record --env lunar-lander-continuous --expert heuristic --episodes 2 \
    --seed 0 --out "$work/damaged.pb" > /dev/null 2>&1; then
  echo "bad_input_sweep: col-env record failed" >&2
  exit 1
fi
mid=$(($(stat -c %s "$work/damaged.pb") / 2))
inverted=$(od -An -tu1 -j "$mid" -N 4 "$work/damaged.pb" |
  awk '{for (i = 1; i <= NF; i++) printf "\\%03o", 255 - $i}')
# shellcheck disable=SC2059  # the format is the octal escapes of the inverted bytes
printf "$inverted" | dd of="$work/damaged.pb" bs=1 seek="$mid" conv=notrunc status=none
touch "$work/a-file"

failures=0 cases=0
# expect CODE BINARY ARGS...: runs it (20 s at most) and checks the code and the message.
expect() {
  local want=$1; shift
  local name=$1; shift
  cases=$((cases + 1))
  local err=$work/stderr
  (cd "$work" && timeout 20 "$bin/$name" "$@" > "$work/stdout" 2> "$err")
  local got=$?
  local why=
  if [[ $got -ne $want ]]; then why="exit $got, expected $want"; fi
  if grep -qE "terminate called|Aborted|Segmentation|AddressSanitizer|runtime error" "$err"; then
    why="${why:+$why; }crashed"
  fi
  if [[ ! -s $err ]]; then why="${why:+$why; }no message on stderr"; fi
  if [[ -n $why ]]; then
    failures=$((failures + 1))
    echo "FAIL: $name $* -> $why"
    sed 's/^/    /' "$err" | head -5
  else
    echo "ok:   $name $* -> $got: $(head -1 "$err" | cut -c1-110)"
  fi
}

# expect_message TEXT: the last case's stderr says TEXT.
expect_message() {
  if ! grep -qF "$1" "$work/stderr"; then
    failures=$((failures + 1))
    echo "FAIL: the last case's message does not say '$1'"
  fi
}

# col-train
expect 2 col-train --config "$work/missing.toml" --out "$work/r1"
expect 2 col-train --config "$work/unclosed-array.toml" --out "$work/r2"
expect 2 col-train --config "$work/unclosed-quote.toml" --out "$work/r3"
expect 2 col-train --config "$work/huge-network.toml" --out "$work/r4"
expect 2 col-train --config "$work/unknown-key.toml" --out "$work/r5"
expect 2 col-train --config "$work/wrong-type.toml" --out "$work/r6"
expect 2 col-train --env nope --out "$work/r7"
expect 2 col-train --env-steps -5 --out "$work/r8"
expect 2 col-train --bogus-flag
expect 1 col-train --demos "$work/garbage.pb" --out "$work/r9"
expect 1 col-train --demos "$work/missing.pb" --out "$work/r10"
expect 1 col-train --demos "$work/damaged.pb" --out "$work/r11"
expect_message "checksum does not match"
# col-launch (all before any child starts)
expect 2 col-launch --config "$work/unclosed-array.toml" --out "$work/l1"
expect 2 col-launch --out "$work/a-file/run" --demos "$work/missing.pb"
expect 2 col-launch --max-seconds -5 --out "$work/l2"
expect 2 col-launch --actors 65 --out "$work/l3"  # 0 is valid: actors join from outside
expect 2 col-launch --config "$work/huge-network.toml" --out "$work/l4"
# A child that cannot start (its demonstration file is not there): col-launch gives up at the
# second failure within 3 s, not ten restarts later, and says why on its own stderr.
expect 1 col-launch --out "$work/l5" --demos "$work/missing.pb" --actors 1 --evaluators 0 \
  --no-plot --dds-domain "$COL_TEST_DOMAIN"
expect_message "col-replay failed (exit 1): col-replay: $work/missing.pb: no such demonstration file"
# col-learner, col-actor
expect 2 col-learner --config "$work/unclosed-quote.toml" --out "$work/n1"
expect 2 col-learner --config "$work/huge-network.toml" --out "$work/n2"
expect 2 col-learner --env nope --out "$work/n3"
expect 2 col-actor --config "$work/unclosed-array.toml"
expect 2 col-actor --env nope
expect 2 col-actor --bogus-flag
expect 2 col-actor --pilot-timeout-ms 0
# col-pilot
expect 2 col-pilot
expect 2 col-pilot intervene
expect 2 col-pilot intervene --actor 0 --input joystick
expect 2 col-pilot intervene --actor 0 --heartbeat-ms 5
expect 2 col-pilot intervene --actor -1
# col-replay
expect 2 col-replay --config "$work/unclosed-quote.toml" serve
expect 2 col-replay serve --env nope
expect 2 col-replay serve --checkpoint "$work/a-file/replay.ckpt"
expect 2 col-replay serve --agent-capacity -1
# col-env
expect 2 col-env record --env nope --expert heuristic --episodes 1 --out "$work/d.pb"
expect 2 col-env rollout --env lunar-lander-continuous --policy nope
expect 1 col-env inspect "$work/garbage.pb"
expect 1 col-env inspect "$work/missing.pb"
expect 1 col-env inspect "$work/damaged.pb"
expect_message "checksum does not match"
expect 2 col-env bogus-subcommand

echo "bad_input_sweep: $cases cases, $failures failed"
[[ $failures -eq 0 ]]
