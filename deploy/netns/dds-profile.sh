#!/usr/bin/env bash
# Writes one host's copy of a multi-host Fast DDS profile (deploy/fastdds/lan.xml
# or discovery-server.xml) to stdout, with that host's interface in the UDP
# allow-list and, for discovery-server, the server's address. Fast DDS 2.9 reads
# no environment variables inside XML, so each host gets a rendered file.
#
# Usage: dds-profile.sh lan [IFACE_OR_ADDR]
#        dds-profile.sh discovery-server [IFACE_OR_ADDR] [SERVER[:PORT]]
#   IFACE_OR_ADDR  interface name (eth0) or IPv4 address; default $COL_DDS_INTERFACE
#   SERVER[:PORT]  discovery server address or host name; default: the first entry
#                  of $ROS_DISCOVERY_SERVER (Fast DDS's own variable, "ADDR:PORT;...");
#                  the port defaults to 11811.
# Example: dds-profile.sh discovery-server eth0 10.0.0.5:11811 > /etc/col/ds.xml
set -euo pipefail

die() { echo "dds-profile.sh: $*" >&2; exit 2; }

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# The profiles sit in deploy/fastdds in a checkout and next to this script's
# folder in an installed tree (share/col/netns -> share/col/fastdds).
profiles_dir=${COL_FASTDDS_DIR:-$here/../fastdds}

is_ipv4() { [[ $1 =~ ^[0-9]{1,3}(\.[0-9]{1,3}){3}$ ]]; }

# An interface name or address -> the IPv4 address Fast DDS allow-lists.
interface_address() {
  local v=$1 a
  if is_ipv4 "$v"; then echo "$v"; return; fi
  a=$(ip -4 -o addr show dev "$v" 2>/dev/null | awk '{split($4, p, "/"); print p[1]; exit}')
  [[ -n $a ]] || die "interface '$v' has no IPv4 address (COL_DDS_INTERFACE or argument)"
  echo "$a"
}

# A host name or address -> an IPv4 address (the XML locator wants an address).
host_address() {
  local v=$1 a
  if is_ipv4 "$v"; then echo "$v"; return; fi
  a=$(getent ahostsv4 "$v" 2>/dev/null | awk '{print $1; exit}')
  [[ -n $a ]] || die "cannot resolve discovery server host '$v'"
  echo "$a"
}

profile=${1:-}
case "$profile" in
  lan|discovery-server) ;;
  *) die "usage: dds-profile.sh lan|discovery-server [IFACE_OR_ADDR] [SERVER[:PORT]]" ;;
esac
template=$profiles_dir/$profile.xml
[[ -f $template ]] || die "profile template $template not found (set COL_FASTDDS_DIR)"

iface=${2:-${COL_DDS_INTERFACE:-}}
[[ -n $iface ]] || die "no interface: pass one or set COL_DDS_INTERFACE"
addr=$(interface_address "$iface")

sed_args=(-e "s|<address>[^<]*</address><!-- COL_DDS_INTERFACE -->|<address>$addr</address><!-- COL_DDS_INTERFACE -->|")
if [[ $profile == discovery-server ]]; then
  server=${3:-${ROS_DISCOVERY_SERVER:-}}
  server=${server%%;*}
  [[ -n $server ]] || die "no discovery server: pass SERVER[:PORT] or set ROS_DISCOVERY_SERVER"
  server_host=${server%%:*}
  server_port=11811
  [[ $server == *:* ]] && server_port=${server##*:}
  [[ $server_port =~ ^[0-9]+$ ]] || die "discovery server port '$server_port' is not a number"
  server_addr=$(host_address "$server_host")
  sed_args+=(-e "s|<address>[^<]*</address><!-- COL_DS_ADDRESS -->|<address>$server_addr</address><!-- COL_DS_ADDRESS -->|"
             -e "s|<port>[^<]*</port><!-- COL_DS_PORT -->|<port>$server_port</port><!-- COL_DS_PORT -->|")
fi
sed "${sed_args[@]}" "$template"
