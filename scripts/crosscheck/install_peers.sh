#!/usr/bin/env bash
# Install the three peer codes as peer-codes.md measured them, idempotently:
#   YADE 2023.02a and LIGGGHTS-PUBLIC 3.8.0 from Debian (apt-get; needs root),
#   LAMMPS (22 Jul 2025) with MPICH from PyPI into a venv at $LMP_PREFIX
#   (default target/peers/lammps in the project, ignored by git), plus matplotlib there for the report's overlays.
# Already-installed pieces are left alone, so a second run costs seconds.
set -euo pipefail
LMP_PREFIX=${LMP_PREFIX:-$(cd "$(dirname "$0")/../.." && pwd)/target/peers/lammps}
export DEBIAN_FRONTEND=noninteractive
need_apt=()
command -v yade >/dev/null 2>&1 || need_apt+=(yade)
command -v liggghts >/dev/null 2>&1 || need_apt+=(liggghts)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need_apt+=(python3-venv)
if [ ${#need_apt[@]} -gt 0 ]; then
    if [ "$(id -u)" != 0 ]; then
        echo "install_peers.sh: ${need_apt[*]} missing and not root: install them with apt-get" >&2
        exit 1
    fi
    echo "installing ${need_apt[*]} from Debian"
    apt-get update -qq
    apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
if [ ! -x "$LMP_PREFIX/bin/lmp" ] || ! "$LMP_PREFIX/bin/python" -c 'import matplotlib' >/dev/null 2>&1; then
    echo "installing lammps, mpich and matplotlib from PyPI into $LMP_PREFIX"
    [ -x "$LMP_PREFIX/bin/pip" ] || python3 -m venv "$LMP_PREFIX"
    "$LMP_PREFIX/bin/pip" install -q --disable-pip-version-check lammps mpich matplotlib
fi
echo "peers: $(yade --version 2>/dev/null | head -1 || echo yade?) ; LIGGGHTS $(command -v liggghts) ; LAMMPS $LMP_PREFIX/bin/lmp"
