"""Shared pieces of the cross-check scripts: paths, running a peer, failing loudly (core: imports no adapter)."""
import hashlib
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
PEERS_DIR = os.path.join(ROOT, "scripts", "peers")
# LAMMPS lives in a venv inside the ignored build area unless LMP_PREFIX says otherwise.
LMP_PREFIX = os.environ.get("LMP_PREFIX", os.path.join(ROOT, "target", "peers", "lammps"))

# the peers' own generators and mirrors (scripts/peers/<peer>/), which the adapters import by module name
for sub in ("", "yade", "liggghts", "lammps"):
    p = os.path.join(PEERS_DIR, sub) if sub else PEERS_DIR
    if p not in sys.path:
        sys.path.insert(0, p)


class PeerFailure(Exception):
    """A peer run failed or left no usable output; the message names the case and the peer."""


def fail(case, peer, msg):
    raise PeerFailure("case %s, peer %s: %s" % (case.name, peer, msg))


def run_peer(case, peer, cmd, cwd, env=None, expect=()):
    """Run cmd in cwd; raise PeerFailure if it exits non-zero or any file of `expect` is missing or empty."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    try:
        r = subprocess.run(cmd, cwd=cwd, env=full_env, capture_output=True, text=True, timeout=600)
    except FileNotFoundError as e:
        fail(case, peer, "cannot start %s: %s" % (cmd[0], e))
    except subprocess.TimeoutExpired:
        fail(case, peer, "%s did not finish in 600 s" % " ".join(cmd))
    with open(os.path.join(cwd, "peer.stdout"), "w") as fh:
        fh.write(r.stdout)
    with open(os.path.join(cwd, "peer.stderr"), "w") as fh:
        fh.write(r.stderr)
    if r.returncode != 0:
        tail = (r.stdout[-1500:] + "\n" + r.stderr[-1500:]).strip()
        fail(case, peer, "%s exited with status %d in %s\n%s" % (" ".join(cmd), r.returncode, cwd, tail))
    for f in expect:
        p = os.path.join(cwd, f)
        if not os.path.exists(p) or os.path.getsize(p) == 0:
            fail(case, peer, "%s exited 0 but wrote no %s (in %s)" % (" ".join(cmd), f, cwd))
    return r


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        h.update(fh.read())
    return h.hexdigest()


def git_revision():
    """HEAD of the repository, and whether the generator files differ from it."""
    def git(*args):
        r = subprocess.run(["git", "-C", ROOT] + list(args), capture_output=True, text=True)
        return r.stdout.rstrip("\n") if r.returncode == 0 else None
    head = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--", "scripts/crosscheck", "scripts/peers")
    files = {}
    for d in (os.path.join(ROOT, "scripts", "crosscheck"), PEERS_DIR):
        for dirpath, dirnames, filenames in os.walk(d):
            dirnames[:] = [x for x in dirnames if x != "__pycache__"]
            for f in sorted(filenames):
                if f.endswith((".py", ".sh")):
                    p = os.path.join(dirpath, f)
                    files[os.path.relpath(p, ROOT)] = sha256_file(p)
    h = hashlib.sha256()
    for k, v in sorted(files.items()):
        h.update(("%s %s\n" % (v, k)).encode())
    return {"git_revision": head, "uncommitted_changes": bool(status),
            "uncommitted_files": status.splitlines() if status else [],
            "files_sha256": h.hexdigest(),
            "files": "sha256 over the lines '<sha256> <path>' of every .py/.sh under scripts/crosscheck and "
                     "scripts/peers, sorted by path (%d files)" % len(files)}
