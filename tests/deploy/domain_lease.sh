# Sourced by test scripts: lease_domain sets COL_TEST_DOMAIN to a DDS domain id that no
# other test process on this machine holds, by the same exclusive flock on
# /tmp/col-test-domains/N.lock that the C++ tests take (tests/dds/domain_lease.h). The
# lock is held by an fd of this shell (and the children that inherit it) and dropped by
# the kernel when they end.
lease_domain() {
  local dir=/tmp/col-test-domains first=10 last=232 n start i d fd
  mkdir -p "$dir" && chmod 1777 "$dir" 2>/dev/null
  n=$((last - first + 1)) start=$(($$ * 7919 % n))
  for ((i = 0; i < n; i++)); do
    d=$((first + (start + i) % n))
    exec {fd}>>"$dir/$d.lock" || continue
    if flock -n "$fd"; then
      COL_TEST_DOMAIN=$d
      return 0
    fi
    exec {fd}>&-
  done
  echo "lease_domain: every DDS domain $first..$last is held by another process" >&2
  return 1
}
