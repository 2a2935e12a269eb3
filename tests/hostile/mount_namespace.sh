# Sourced by the tests that mount a tmpfs: `in_private_mount_namespace "$0" "$@"` re-runs the
# calling script in a private mount namespace (as root), so its mounts stay its own.
in_private_mount_namespace() {
  local script=$1
  shift
  if [[ $(id -u) -ne 0 ]]; then echo "$(basename "$script"): needs root (a tmpfs mount)"; exit 1; fi
  if [[ -z "${SRMT_IN_NAMESPACE:-}" ]]; then
    exec env SRMT_IN_NAMESPACE=1 unshare -m --propagation private bash "$script" "$@"
  fi
}
