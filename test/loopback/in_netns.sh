#!/usr/bin/env bash
# Runs a loopback scenario in a private network namespace of its own (root:
# unshare --net; otherwise a user namespace, unshare -rn), through
# test/lcm_netns_run.sh, so LCM's udpm never touches the host's network.
# Usage: in_netns.sh SOURCE_DIR SCRIPT ARGS...
set -euo pipefail
SRC=$1
shift
if [ "$(id -u)" = 0 ]; then
  exec unshare --net bash "$SRC/test/lcm_netns_run.sh" bash "$@"
else
  exec unshare -rn bash "$SRC/test/lcm_netns_run.sh" bash "$@"
fi
