"""cplslamd + cplslam-replay in lock-step over UDP multicast inside a private network
namespace created and deleted here (DEVELOPERS.md, "Networking"): loopback only, the
multicast route on lo, ttl=0. Needs root and `ip netns`; NetnsUnavailable otherwise.

run_lockstep() also starts record_last_map.py (with this Python) in the namespace, so the
final map is the certified_map_t message itself, decoded later with the lcm-gen types
(record_map=False leaves it out: benchmarks, where a second listener decoding every map
in Python would compete with the daemon and the replayer for the two cores).
"""
import os
import shutil
import signal
import subprocess
import sys
import time

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
SCRIPTS = os.path.dirname(os.path.abspath(__file__))


class NetnsUnavailable(RuntimeError):
    pass


def _netns_sh(*commands):
    """Runs `commands` (a shell snippet) after sourcing scripts/netns.sh, the helper the
    shell scripts share; returns the CompletedProcess (stderr has the reason on failure)."""
    snippet = '. "$1"; shift; ' + "; ".join(commands)
    return subprocess.run(["bash", "-c", snippet, "netns", os.path.join(SCRIPTS, "netns.sh")],
                          capture_output=True, text=True)


class PrivateNetns:
    def __init__(self, prefix="cplslam-py"):
        self.name = f"{prefix}-{os.getpid()}"

    def __enter__(self):
        if shutil.which("ip") is None:
            raise NetnsUnavailable("a private network namespace needs root and iproute2 ('ip')")
        r = _netns_sh(f'netns_available && netns_create "{self.name}" || {{ echo "$NETNS_WHY" >&2; exit 1; }}')
        if r.returncode != 0:
            raise NetnsUnavailable(r.stderr.strip() or f"cannot create network namespace {self.name}")
        return self

    def exec_prefix(self):
        return ["ip", "netns", "exec", self.name]

    def __exit__(self, *exc):
        _netns_sh(f'netns_delete "{self.name}"')
        return False


def udp_counters(ns):
    """The namespace's kernel UDP counters (/proc/net/snmp "Udp:" lines), e.g.
    RcvbufErrors: datagrams dropped because a socket's receive buffer was full."""
    lines = [l.split() for l in subprocess.run(ns.exec_prefix() + ["cat", "/proc/net/snmp"], capture_output=True,
                                               text=True, check=True).stdout.splitlines() if l.startswith("Udp:")]
    return {k: int(v) for k, v in zip(lines[0][1:], lines[1][1:])} if len(lines) >= 2 else {}


def _rss_mb(pid):
    """Resident memory of a process in MB (0 if it is gone)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def _stop(proc, what, timeout=30):
    """SIGINT, then wait; returns the exit code (kills and raises after timeout)."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise RuntimeError(f"{what} did not exit within {timeout} s of SIGINT") from None


def run_lockstep(build_dir, dataset, outdir, timeout_s=30, quiet=True, record_map=True):
    """Streams `dataset` to a fresh cplslamd in lock-step, one measurement_batch_t per
    step (so the daemon solves once per pose, as iSAM2 updates once). Writes into outdir:
    cplslamd.jsonl (daemon log), latency.jsonl (replayer), map.g2o (--final-map),
    map.lcmlog (the last certified_map_t, if record_map), *.stderr. Returns outdir's paths
    as a dict."""
    return run_stream(build_dir, dataset, outdir, ["--lockstep", "--batch", "1", "--timeout", str(timeout_s)],
                      quiet=quiet, record_map=record_map)


def run_stream(build_dir, dataset, outdir, replay_args, quiet=True, record_map=True, daemon_args=()):
    """As run_lockstep, with the replayer's pacing given by `replay_args` (e.g.
    ["--rate", "100"], or [] for as fast as possible) and cplslamd's flags beyond
    --lcm-url/--log/--status-period in `daemon_args`. Also samples the daemon's
    peak resident memory (paths["daemon_peak_rss_mb"]) and counts the datagrams the
    namespace's kernel dropped for a full socket buffer (paths["udp_rcvbuf_errors"]; the
    replayer's and the map recorder's sockets count too)."""
    daemon = os.path.join(build_dir, "daemon", "cplslamd")
    replay = os.path.join(build_dir, "replay", "cplslam-replay")
    for b in (daemon, replay):
        if not os.access(b, os.X_OK):
            raise FileNotFoundError(f"{b} not built")
    os.makedirs(outdir, exist_ok=True)
    paths = {k: os.path.join(outdir, f) for k, f in (
        ("log", "cplslamd.jsonl"), ("latency", "latency.jsonl"), ("map", "map.g2o"), ("map_log", "map.lcmlog"))}
    for p in paths.values():
        if os.path.exists(p):
            os.remove(p)
    with PrivateNetns() as ns, open(os.path.join(outdir, "cplslamd.stderr"), "w") as derr, \
            open(os.path.join(outdir, "recorder.stderr"), "w") as rerr:
        recorder = None
        if record_map:
            recorder = subprocess.Popen(ns.exec_prefix() + [sys.executable, os.path.join(SCRIPTS, "record_last_map.py"),
                                        "--lcm-url", URL, "--output", paths["map_log"]],
                                        stdout=subprocess.PIPE, stderr=rerr, text=True)
        daemon_proc = None
        try:
            if recorder is not None and recorder.stdout.readline().strip() != "ready":
                raise RuntimeError(f"record_last_map.py did not start, see {rerr.name}")
            daemon_proc = subprocess.Popen(ns.exec_prefix() + [daemon, "--lcm-url", URL, "--log", paths["log"],
                                           "--status-period", "0.5", *daemon_args], stderr=derr)
            time.sleep(0.5)  # let the daemon open its socket
            cmd = ns.exec_prefix() + [replay, dataset, "--lcm-url", URL, *replay_args,
                                      "--latency", paths["latency"], "--final-map", paths["map"]]
            if quiet:
                cmd.append("--quiet")
            out_path = os.path.join(outdir, "replay.out")  # a file: a pipe could fill and block
            with open(out_path, "w") as out:
                replay_proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, text=True)
                paths["daemon_peak_rss_mb"] = 0.0
                while replay_proc.poll() is None:
                    paths["daemon_peak_rss_mb"] = max(paths["daemon_peak_rss_mb"], _rss_mb(daemon_proc.pid))
                    time.sleep(0.05)
            r = replay_proc
            paths["udp_rcvbuf_errors"] = udp_counters(ns).get("RcvbufErrors", 0)
            with open(out_path) as f:
                r.stdout = f.read()
            paths["replay_output"] = r.stdout
            if r.returncode != 0:
                raise RuntimeError(f"cplslam-replay exited with {r.returncode}:\n{r.stdout}")
            if _stop(daemon_proc, "cplslamd") != 0:
                raise RuntimeError(f"cplslamd exited with an error, see {derr.name}")
            if recorder is not None:
                time.sleep(0.2)  # the daemon's final map is in flight
                if _stop(recorder, "record_last_map.py") != 0:
                    raise RuntimeError(f"no map recorded, see {rerr.name}")
        finally:
            for p in (daemon_proc, recorder):
                if p is not None and p.poll() is None:
                    p.kill()
                    p.wait()
    return paths
