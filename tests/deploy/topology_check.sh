#!/usr/bin/env bash
# Checks that col's deploy files agree with each other and with the binaries:
#   1. deploy/docker-compose.yml validates (docker-compose config -q, with
#      deploy/topology.env), and refuses to render without it;
#   2. the compose services and the netns topology (run.sh --print, both modes)
#      run the same processes (one evaluator in each), and each passes its role's flags from
#      topology.env (COL_*_FLAGS) unchanged;
#   3. every flag either of them passes is one the binary accepts (its --help);
#   4. every DDS profile they select is a participant profile of
#      deploy/fastdds/<name>.xml that Fast DDS loads (netns_monitor --check, on
#      loopback), next to the col-writer/col-reader profiles col's participants
#      need; the Discovery Server port and id match topology.env.
# Needs docker-compose (Debian: apt-get install --no-install-recommends
# docker-compose) and the built binaries; fails, never skips, without them.
# Usage: topology_check.sh --bin-dir DIR
set -euo pipefail

bin_dir=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    *) echo "topology_check: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
src=${COL_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
cd "$src"
failures=0
fail() { echo "topology_check FAIL: $*" >&2; failures=$((failures + 1)); }
pass() { echo "topology_check ok: $*"; }

[[ -n $bin_dir ]] || { echo "topology_check: --bin-dir is required" >&2; exit 2; }
command -v docker-compose >/dev/null ||
  { echo "topology_check FAIL: docker-compose not installed (apt-get install --no-install-recommends docker-compose)" >&2; exit 1; }

env_file=deploy/topology.env
compose=(docker-compose --env-file "$env_file" -f deploy/docker-compose.yml)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# 1. The compose file validates, and only with topology.env.
if "${compose[@]}" config -q 2> "$work/err"; then
  pass "docker-compose config -q"
else
  fail "docker-compose config: $(cat "$work/err")"
fi
if docker-compose -f deploy/docker-compose.yml --env-file /dev/null config -q 2>/dev/null; then
  fail "docker-compose.yml renders without topology.env (its values must come from there)"
else
  pass "docker-compose.yml refuses to render without topology.env"
fi
"${compose[@]}" --profile setup config > "$work/compose.yml"

# 2. The netns topology's command lines, both modes.
for mode in lan ds; do
  deploy/netns/run.sh --run-id check --mode "$mode" --bin-dir BIN --demos DEMOS --out OUT --print \
    > "$work/netns-$mode.txt"
done

# 2-4 are compared in one place: the parsed compose file, the netns lines, the
# topology and the --help of each binary.
for b in col-replay col-learner col-actor col-env; do
  if [[ -x $bin_dir/$b ]]; then
    "$bin_dir/$b" --help > "$work/help-$b.txt" 2>&1 || true
    # Subcommands (col-replay serve, col-env record) list their own flags.
    for sub in serve record; do
      "$bin_dir/$b" "$sub" --help >> "$work/help-$b.txt" 2>&1 || true
    done
  else
    fail "$bin_dir/$b not built: cannot check its flags"
  fi
done

python3 - "$work" "$env_file" <<'PY' || failures=$((failures + $?))
import os, re, shlex, subprocess, sys
import yaml

work, env_file = sys.argv[1], sys.argv[2]
errors = []

def env_values(path):
    # The subset topology.env is written in: KEY=VALUE / KEY="VALUE ${KEY2}".
    out = {}
    for line in open(path):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        key, _, value = line.partition("=")
        value = value.strip()
        if len(value) >= 2 and value[0] == value[-1] == '"':
            value = value[1:-1]
        out[key] = re.sub(r"\$\{(\w+)\}", lambda m: out[m.group(1)], value)
    return out

topo = env_values(env_file)
compose = yaml.safe_load(open(os.path.join(work, "compose.yml")))
services = compose["services"]

def words(cmd):
    return cmd if isinstance(cmd, list) else shlex.split(cmd)

def contains(seq, sub):
    n = len(sub)
    return any(seq[i:i + n] == sub for i in range(len(seq) - n + 1))

role_flags = {"col-replay": "COL_REPLAY_FLAGS", "col-learner": "COL_LEARNER_FLAGS",
              "col-actor": "COL_ACTOR_FLAGS"}

# Processes and their argument lists, per source.
compose_cmds = {name: words(s["command"]) for name, s in services.items() if "command" in s}
netns_cmds = {}
for mode in ("lan", "ds"):
    for line in open(os.path.join(work, f"netns-{mode}.txt")):
        host, name, *argv = line.split()
        argv[0] = os.path.basename(argv[0])
        netns_cmds[(mode, name)] = argv

compose_procs = {argv[0] for name, argv in compose_cmds.items() if name != "demos"}
netns_procs = {argv[0] for (mode, _), argv in netns_cmds.items() if mode == "ds"}
if compose_procs != netns_procs:
    errors.append(f"processes differ: compose runs {sorted(compose_procs)}, "
                  f"netns runs {sorted(netns_procs)}")
else:
    print(f"topology_check ok: compose and netns run the same processes {sorted(compose_procs)}")

# Both run one evaluator (col-actor --eval), in both netns modes.
def evaluators(cmds, mode=None):
    return sum(1 for key, argv in cmds.items()
               if argv[0] == "col-actor" and "--eval" in argv and (mode is None or key[0] == mode))
if evaluators(compose_cmds) != 1:
    errors.append(f"compose runs {evaluators(compose_cmds)} evaluators, expected 1")
for mode in ("lan", "ds"):
    if evaluators(netns_cmds, mode) != 1:
        errors.append(f"netns --mode {mode} runs {evaluators(netns_cmds, mode)} evaluators, expected 1")
print("topology_check ok: one evaluator in compose and in the netns topology")

# Each role passes its topology.env flags unchanged, in both places.
for source, cmds in (("compose", compose_cmds), ("netns", netns_cmds)):
    for key, argv in cmds.items():
        binary = argv[0]
        if binary not in role_flags:
            continue
        want = shlex.split(topo[role_flags[binary]])
        if binary == "col-actor" and "--eval" in argv:
            want = shlex.split(topo["COL_EVALUATOR_FLAGS"])
        if not contains(argv[1:], want):
            errors.append(f"{source} {key}: does not pass {' '.join(want)} from topology.env")
print("topology_check ok: role flags compared with topology.env")

# Every flag passed is accepted by the binary.
def accepted(binary):
    path = os.path.join(work, f"help-{binary}.txt")
    if not os.path.exists(path):
        return None
    return set(re.findall(r"--[a-z0-9][a-z0-9_-]*", open(path).read()))

# Flags the netns scripts and the container entry point append.
appended = {"col-replay": ["--dds-profile", "--dds-profile-file", "--dds-domain"],
            "col-learner": ["--dds-profile", "--dds-profile-file", "--dds-domain"],
            "col-actor": ["--dds-profile", "--dds-profile-file", "--dds-domain",
                          "--actor-id", "--seed"]}
checked = 0
for source, cmds in (("compose", compose_cmds), ("netns", netns_cmds)):
    for key, argv in cmds.items():
        binary = argv[0]
        if not binary.startswith("col-"):
            continue
        ok = accepted(binary)
        if ok is None:
            continue  # reported by the shell part
        for flag in [a.split("=")[0] for a in argv[1:] if a.startswith("--")] + appended.get(binary, []):
            checked += 1
            if flag not in ok:
                errors.append(f"{source} {key}: {binary} does not accept {flag}")
print(f"topology_check ok: {checked} flags looked up in the binaries' --help")

# Profiles: every one selected exists in its file with col's endpoint profiles.
selected = {topo["COL_LAN_PROFILE"], topo["COL_DS_PROFILE"]}
for name, s in services.items():
    env = s.get("environment") or {}
    if "COL_DDS_PROFILE" in env:
        selected.add(env["COL_DDS_PROFILE"])
for argv in netns_cmds.values():
    if "--dds-profile" in argv:
        selected.add(argv[argv.index("--dds-profile") + 1])
for profile in sorted(selected):
    path = f"deploy/fastdds/{profile}.xml"
    if not os.path.exists(path):
        errors.append(f"profile {profile}: {path} missing")
        continue
    text = open(path).read()
    for kind, pname in (("participant", profile), ("data_writer", "col-writer"),
                        ("data_reader", "col-reader")):
        if not re.search(rf'<{kind} profile_name="{re.escape(pname)}"', text):
            errors.append(f"{path}: no <{kind} profile_name=\"{pname}\">")
    if "<type>SHM</type>" in text:
        errors.append(f"{path}: a multi-host profile must not enable shared memory")
print(f"topology_check ok: profiles {sorted(selected)} present with col-writer/col-reader")

ds = open("deploy/fastdds/discovery-server.xml").read()
port = re.search(r"<port>(\d+)</port><!-- COL_DS_PORT -->", ds)
if not port or port.group(1) != topo["COL_DS_PORT"]:
    errors.append(f"discovery-server.xml port {port and port.group(1)} != COL_DS_PORT {topo['COL_DS_PORT']}")
# fast-discovery-server -i N uses GUID prefix 44.53.N.5f.45.50.52.4f.53.49.4d.41.
prefix = "44.53.%02x.5f.45.50.52.4f.53.49.4d.41" % int(topo["COL_DS_ID"])
if f'<RemoteServer prefix="{prefix}">' not in ds:
    errors.append(f"discovery-server.xml does not name server id {topo['COL_DS_ID']} ({prefix})")
ds_cmd = compose_cmds.get("discovery", [])
if ds_cmd[:1] != ["fast-discovery-server"] or not contains(ds_cmd, ["-i", topo["COL_DS_ID"]]) \
        or not contains(ds_cmd, ["-p", topo["COL_DS_PORT"]]):
    errors.append(f"compose discovery service {ds_cmd} does not match COL_DS_ID/COL_DS_PORT")
print("topology_check ok: Discovery Server id and port compared")

for e in errors:
    print(f"topology_check FAIL: {e}", file=sys.stderr)
sys.exit(min(len(errors), 100))
PY

# 4b. Fast DDS itself loads each profile (as shipped: loopback only).
if [[ -x $bin_dir/netns_monitor ]]; then
  # shellcheck source=tests/deploy/domain_lease.sh
  source "$src/tests/deploy/domain_lease.sh"
  lease_domain || fail "no free DDS domain to load the profiles on"
  domain=${COL_TEST_DOMAIN:-10}
  for profile in lan discovery-server; do
    if out=$(timeout 30 "$bin_dir/netns_monitor" --check --no-transitions --dds-domain "$domain" \
        --dds-profile "$profile" --dds-profile-file "deploy/fastdds/$profile.xml" 2>&1); then
      pass "Fast DDS loads profile $profile"
    else
      fail "Fast DDS refuses profile $profile: $out"
    fi
  done
else
  fail "$bin_dir/netns_monitor not built: cannot load the profiles in Fast DDS"
fi

if ((failures > 0)); then
  echo "topology_check: $failures failure(s)" >&2
  exit 1
fi
echo "topology_check: PASS"
