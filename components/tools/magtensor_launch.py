#!/usr/bin/env python3
"""Process launching for the magtensor DDS suite, shared by the multi-process tests
(tests/multiprocess/mp_harness.py) and the demo (deploy/demo.py): start a process with its
stderr (structured log lines) pumped into memory and a log file, wait for a log line or an
exit with a timeout, stop with SIGTERM, and find Fast DDS shared-memory files and zombie
children left behind. python3 standard library only.
"""
import fcntl
import json
import os
import re
import signal
import subprocess
import threading
import time

SHM = "/dev/shm"


class LaunchError(Exception):
    pass


def check(cond, message):
    if not cond:
        raise LaunchError(message)


LOOPBACK_PARTICIPANT = "magtensor_participant_loopback"


class Proc:
    def __init__(self, name, args, workdir):
        self.name = name
        # Tests and the demo run on one host: keep every DDS process on loopback transports
        # (deploy/qos/magtensor.xml) so nothing is sent to any other address.
        if "--config" in args and "--participant-profile" not in args:
            args = list(args) + ["--participant-profile", LOOPBACK_PARTICIPANT]
        self.args = args
        self.lines = []
        self.cond = threading.Condition()
        self.log_path = os.path.join(workdir, name + ".log")
        # Never through a planted symlink (a compensation.log -> victim overwrote the victim).
        self.log = os.fdopen(os.open(self.log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW, 0o644), "w")
        self.p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.stdout = ""
        self.shm_seen = set()  # Fast DDS shared-memory files this process mapped
        self.t_maps = threading.Thread(target=self._watch_maps, daemon=True)
        self.t_maps.start()
        self.t_err = threading.Thread(target=self._pump_err, daemon=True)
        self.t_out = threading.Thread(target=self._pump_out, daemon=True)
        self.t_err.start()
        self.t_out.start()

    def _pump_err(self):
        for line in self.p.stderr:
            with self.cond:
                self.lines.append(line.rstrip("\n"))
                self.log.write(line)
                self.log.flush()
                self.cond.notify_all()

    def _watch_maps(self):
        # Segments have random names: to know which ones are ours, note what the process maps.
        while self.p.poll() is None:
            try:
                with open(f"/proc/{self.p.pid}/maps") as f:
                    for line in f:
                        i = line.find(SHM + "/fastrtps_")
                        if i >= 0:
                            self.shm_seen.add(os.path.basename(line[i:].split()[0]))
            except OSError:
                pass
            time.sleep(0.1)

    def _pump_out(self):
        self.stdout = self.p.stdout.read()

    def wait_writer_match(self, topic, who, timeout, start=0):
        """Waits for this process's writer of magtensor/TOPIC to log its own side of a match with
        the participant named who (a reader can see the writer before the writer sees it, and a
        VOLATILE writer sends nothing to a reader it has not matched); returns the index after
        that line, so consecutive waits each need a new match."""
        return self.wait_log(rf'event=endpoint_matched topic=magtensor/{topic} side=writer readers=\d+ '
                             rf'remote="[^"]*\({who}@', timeout, start)[1] + 1

    def wait_log(self, pattern, timeout, start=0):
        """Waits for a stderr line matching pattern; returns (match, index)."""
        rx = re.compile(pattern)
        deadline = time.monotonic() + timeout
        i = start
        with self.cond:
            while True:
                while i < len(self.lines):
                    m = rx.search(self.lines[i])
                    if m:
                        return m, i
                    i += 1
                if self.p.poll() is not None and i >= len(self.lines):
                    # give the pump a moment to deliver the last lines
                    self.cond.wait(0.2)
                    if i >= len(self.lines):
                        raise LaunchError(f"{self.name} exited ({self.p.returncode}) before logging /{pattern}/; "
                                          f"log: {self.log_path}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise LaunchError(f"{self.name}: no log line /{pattern}/ within {timeout} s; log: {self.log_path}")
                self.cond.wait(min(left, 0.5))

    def wait_exit(self, timeout):
        try:
            rc = self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            raise LaunchError(f"{self.name} did not exit within {timeout} s; log: {self.log_path}")
        self.t_out.join(5)
        self.t_err.join(5)
        return rc

    def stop(self, timeout=10):
        """SIGTERM and wait: a clean shutdown exits 0."""
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGTERM)
        return self.wait_exit(timeout)

    def json(self):
        try:
            return json.loads(self.stdout.strip().splitlines()[-1])
        except Exception:
            raise LaunchError(f"{self.name}: no JSON summary on stdout: {self.stdout!r}")


def clean_stale_shm():
    """Removes Fast DDS shared-memory segments of dead processes (`fastdds shm clean`, from
    fastdds-tools; it leaves segments of live processes alone). Returns a message."""
    try:
        r = subprocess.run(["fastdds", "shm", "clean"], capture_output=True, text=True, timeout=60)
        return (r.stdout + r.stderr).strip() or "fastdds shm clean: done"
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"fastdds shm clean not run: {e}"


def safe_output_dir(path=None, prefix="magtensor-"):
    """An output folder: a fresh one (mkdtemp) when `path` is None; otherwise `path`, created if
    missing and refused if it is a symlink or owned by another user."""
    import tempfile
    if path is None:
        return tempfile.mkdtemp(prefix=prefix)
    if os.path.islink(path):
        raise LaunchError(f"output folder {path} is a symlink; refusing")
    os.makedirs(path, mode=0o755, exist_ok=True)
    st = os.lstat(path)
    if st.st_uid != os.getuid():
        raise LaunchError(f"output folder {path} belongs to uid {st.st_uid}, not to us; refusing")
    return path


def shm_files():
    try:
        return {f for f in os.listdir(SHM) if f.startswith("fastrtps_") or f.startswith("sem.fastrtps_")}
    except FileNotFoundError:
        return set()


def locked(path):
    try:
        with open(path, "ab") as fd:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except OSError:
        return True


def _lock_base(name):
    """The segment or port a Fast DDS shared-memory file belongs to."""
    if name.startswith("sem.") and name.endswith("_mutex"):
        return name[4:-6]
    if name.endswith("_el") or name.endswith("_sl"):
        return name[:-3]
    return name


def _port_domain(base):
    """DDS domain of a shared-memory port (ports are numbered like UDP: 7400 + 250·domain + …)."""
    m = re.match(r"fastrtps_port(\d+)$", base)
    return (int(m.group(1)) - 7400) // 250 if m else None


def zombie_shm(before, domain=None, owned=None):
    """Fast DDS shared-memory files created since `before` that no live process holds: a file
    is live while the "_el" lock of its segment or port exists and is locked by its owner. (A
    killed process can also leave ports of other, cleanly stopped participants behind without
    their lock file: those count as well.) With `domain`, ports of other domains (other tests
    running in parallel) are left alone; with `owned` (names mapped by this test's processes, see
    Proc.shm_seen), segments nobody of ours mapped are left alone too."""
    out = []
    now = time.time()
    for f in sorted(shm_files() - before):
        try:
            if now - os.path.getmtime(os.path.join(SHM, f)) < 2.0:
                continue  # another process may be creating it right now (parallel tests)
        except OSError:
            continue
        base = _lock_base(f)
        if domain is not None and _port_domain(base) not in (None, domain):
            continue
        if owned is not None and _port_domain(base) is None and base not in owned:
            continue
        lock = os.path.join(SHM, base + "_el")
        if not (os.path.exists(lock) and locked(lock)):
            out.append(f)
    return out


def stop_and_clean(procs, shm_before, domain):
    """Stops every child (SIGTERM, SIGKILL after 10 s), checks for zombies, then removes the
    shared-memory files of `domain` that our processes left behind (waiting out zombie_shm's
    2 s age filter first, so fresh leftovers are seen). Returns (problems, removed): what went
    wrong, and the names of the files removed, for the caller to judge."""
    problems = []
    for p in procs:
        if p.p.poll() is None:
            p.p.send_signal(signal.SIGTERM)
    for p in procs:
        try:
            p.p.wait(10)
        except subprocess.TimeoutExpired:
            problems.append(f"{p.name} ignored SIGTERM; killed")
            p.p.kill()
            p.p.wait(5)
    z = zombie_children()
    if z:
        problems.append(f"zombie children: {z}")
    time.sleep(2.1)  # zombie_shm ignores files younger than 2 s
    owned = set().union(*(p.shm_seen for p in procs)) if procs else set()
    removed = zombie_shm(shm_before, domain, owned)
    for f in removed:
        try:
            os.remove(os.path.join(SHM, f))
        except OSError:
            pass
    if zombie_shm(shm_before, domain, owned):
        problems.append("shared-memory files could not be removed")
    return problems, removed


def zombie_children():
    me = str(os.getpid())
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        fields = stat[stat.rfind(")") + 2:].split()
        if fields[1] == me and fields[0] == "Z":
            found.append(pid)
    return found
