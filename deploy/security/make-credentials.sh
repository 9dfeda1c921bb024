#!/usr/bin/env bash
# Makes the DDS Security credentials of a col deployment (docs/security.md):
# a certificate authority, one identity per role (replay, learner, each actor,
# each evaluator, pilot, launcher), the signed governance document (discovery
# and every topic's data encrypted and signed; unauthenticated participants
# refused) and one signed permissions document per identity granting only
# what its part of the topic table (idl/dds/topics.h) needs.
#
#   deploy/security/make-credentials.sh [--actors N] [--evaluators M] [--days D]
#                                       [--renew] [--bench] OUT
#
# OUT/ca/ holds the CA's key: keep it off the training hosts. OUT/<role>/ is the
# folder a process takes as --security (col-launch takes OUT and hands each
# child its role's folder). Re-running adds the identities that are missing
# (a new actor or host) with the same CA; --renew re-issues every identity's
# certificate and permissions (rotation), keeping the CA. --bench also makes
# bench-sampler, the identity of `col-replay bench-ingest`'s sampler (it seeds
# demonstrations and samples batches); do not give it to a deployment.
# Needs only openssl (Debian's openssl package).
set -euo pipefail

actors=2
evaluators=1
days=365
renew=0
bench=0
out=""
usage() {
  sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
while [[ $# -gt 0 ]]; do
  case "$1" in
    --actors) actors="${2:?--actors needs a number}"; shift 2 ;;
    --evaluators) evaluators="${2:?--evaluators needs a number}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --renew) renew=1; shift ;;
    --bench) bench=1; shift ;;
    -h|--help) usage ;;
    -*) echo "make-credentials.sh: unknown option $1" >&2; usage ;;
    *) [[ -z "$out" ]] || { echo "make-credentials.sh: one OUT folder only" >&2; exit 2; }
       out="$1"; shift ;;
  esac
done
[[ -n "$out" ]] || usage
for n in "$actors" "$evaluators" "$days"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "make-credentials.sh: '$n' is not a number" >&2; exit 2; }
done
command -v openssl >/dev/null || { echo "make-credentials.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }

readonly ORG="col"
readonly COUNTRY="US"
# DDS domains the permissions grant (col-launch picks one in 1..200; tests 100..219).
readonly DOMAIN_MIN=0 DOMAIN_MAX=232

# What each role publishes and subscribes (idl/dds/topics.h; col/pilot_commands
# and col/actor_live are the pilot's, col/demonstrations also the actors'
# interventions). The replay subscribes to col/sample_batches and the learner to
# col/weights only to see, at start, whether another of its role already writes
# them (one topology per domain, idl/dds/sole_writer.h).
declare -A PUB SUB
PUB[replay]="col/sample_batches col/stats col/insert_credit"
SUB[replay]="col/transitions col/demonstrations col/priorities col/sample_requests col/control col/sample_batches"
PUB[learner]="col/sample_requests col/priorities col/weights col/stats"
SUB[learner]="col/sample_batches col/episodes col/control col/weights"
PUB[actor]="col/transitions col/episodes col/stats col/actor_live col/demonstrations"
SUB[actor]="col/weights col/insert_credit col/control col/pilot_commands"
PUB[evaluator]="col/episodes col/stats"
SUB[evaluator]="col/weights col/control"
PUB[pilot]="col/pilot_commands col/demonstrations"
SUB[pilot]="col/actor_live col/stats col/control"
PUB[launcher]="col/control"
SUB[launcher]="col/stats col/episodes"
PUB[bench]="col/demonstrations col/sample_requests"
SUB[bench]="col/sample_batches"

umask 077
mkdir -p "$out/ca"
ca_key="$out/ca/ca.key"
ca_pem="$out/ca/ca.pem"
if [[ ! -f "$ca_key" ]]; then
  openssl ecparam -name prime256v1 -genkey -noout -out "$ca_key"
  openssl req -new -x509 -sha256 -key "$ca_key" -out "$ca_pem" -days $((days * 3)) \
    -subj "/C=$COUNTRY/O=$ORG/CN=col CA" 2>/dev/null
  echo "made CA $ca_pem"
fi

# Subject names in OpenSSL's RFC 2253 order, as Fast DDS compares them.
subject() { echo "CN=$1,O=$ORG,C=$COUNTRY"; }
sign() { # in.xml out.p7s
  openssl smime -sign -in "$1" -text -out "$2" -signer "$ca_pem" -inkey "$ca_key" -md sha256
}
not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

cat > "$out/ca/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign "$out/ca/governance.xml" "$out/ca/governance.p7s"

topics_xml() { for t in $1; do echo "              <topic>$t</topic>"; done; }

identity() { # name role
  local name="$1" role="$2" dir="$out/$1"
  if [[ -f "$dir/cert.pem" && $renew -eq 0 ]]; then
    cp "$out/ca/governance.p7s" "$dir/governance.p7s"
    return
  fi
  mkdir -p "$dir"
  [[ -f "$dir/key.pem" ]] || openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem"
  openssl req -new -sha256 -key "$dir/key.pem" -out "$dir/cert.csr" \
    -subj "/C=$COUNTRY/O=$ORG/CN=$name" 2>/dev/null
  openssl x509 -req -sha256 -in "$dir/cert.csr" -CA "$ca_pem" -CAkey "$ca_key" \
    -CAcreateserial -out "$dir/cert.pem" -days "$days" 2>/dev/null
  rm -f "$dir/cert.csr"
  cat > "$dir/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
    <grant name="$name">
      <subject_name>$(subject "$name")</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range></domains>
        <publish>
          <topics>
$(topics_xml "${PUB[$role]}")
          </topics>
        </publish>
        <subscribe>
          <topics>
$(topics_xml "${SUB[$role]}")
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
  cp "$ca_pem" "$dir/identity_ca.pem"
  cp "$ca_pem" "$dir/permissions_ca.pem"
  cp "$out/ca/governance.p7s" "$dir/governance.p7s"
  echo "made identity $(subject "$name") ($role) in $dir"
}

identity replay replay
identity learner learner
for ((i = 0; i < actors; i++)); do identity "actor-$i" actor; done
for ((j = 0; j < evaluators; j++)); do identity "evaluator-$j" evaluator; done
identity pilot pilot
identity launcher launcher
if [[ $bench -eq 1 ]]; then identity bench-sampler bench; fi
chmod -R go-rwx "$out"
