"""A one-node SLURM cluster (munged, slurmctld, slurmd) in a temporary folder, for the tests.

Everything lives in the folder: the munge key and socket, slurm.conf (non-default ports, no
cgroups: proctrack/linuxproc, task/none), the state, spool, logs and pid files.  The daemons
run in the foreground as children of the test process, so they are stopped by their own PIDs
(:meth:`OneNodeSlurm.stop`, also at exit), whatever happened.  Debian: ``apt-get install
slurm-wlm munge`` (``.ci/run`` does).
"""

from __future__ import annotations

import atexit
import getpass
import os
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

#: Where Debian puts the daemons (not always on a user's PATH).
_SBIN = ("/usr/sbin", "/usr/local/sbin")


def _find(name: str) -> str | None:
    return shutil.which(name) or next((f"{d}/{name}" for d in _SBIN if os.access(f"{d}/{name}", os.X_OK)), None)


def missing() -> list[str]:
    """The programs a one-node cluster needs that this machine lacks."""
    return [p for p in ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "scancel") if _find(p) is None]


def _free_ports(n: int) -> list[int]:
    socks = [socket.socket() for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


class OneNodeSlurm:
    """munged + slurmctld + slurmd with one node of ``cpus`` CPUs, all under ``folder``."""

    def __init__(self, folder, cpus: int | None = None):
        self.folder = Path(folder)
        self.cpus = cpus or os.cpu_count() or 1
        self.node = socket.gethostname().split(".")[0]
        self.procs: list[subprocess.Popen] = []
        self.conf = self.folder / "slurm.conf"
        self.socket = self.folder / "munge" / "munge.socket"

    @property
    def env(self) -> dict:
        """The environment of a SLURM client command (sbatch, squeue, ...) for this cluster."""
        return {k: v for k, v in os.environ.items() if not k.startswith(("SLURM", "MAKE"))} | {
            "SLURM_CONF": str(self.conf)
        }

    def _write_config(self):
        for sub in ("munge", "state", "spool", "log"):
            (self.folder / sub).mkdir(parents=True, exist_ok=True)
        (self.folder / "munge").chmod(0o700)
        key = self.folder / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        ctld_port, d_port = _free_ports(2)
        user = getpass.getuser()
        f = self.folder
        self.conf.write_text(
            "\n".join(
                [
                    "ClusterName=jamming-test",
                    f"SlurmctldHost={self.node}(127.0.0.1)",
                    f"SlurmUser={user}",
                    f"SlurmdUser={user}",
                    f"SlurmctldPort={ctld_port}",
                    f"SlurmdPort={d_port}",
                    "AuthType=auth/munge",
                    "CredType=cred/munge",
                    f"AuthInfo=socket={self.socket}",
                    f"StateSaveLocation={f}/state",
                    f"SlurmdSpoolDir={f}/spool",
                    f"SlurmctldPidFile={f}/slurmctld.pid",
                    f"SlurmdPidFile={f}/slurmd.pid",
                    f"SlurmctldLogFile={f}/log/slurmctld.log",
                    f"SlurmdLogFile={f}/log/slurmd.log",
                    "ProctrackType=proctrack/linuxproc",
                    "TaskPlugin=task/none",
                    "SelectType=select/cons_tres",
                    "SelectTypeParameters=CR_Core",
                    "SchedulerType=sched/backfill",
                    "SchedulerParameters=sched_min_interval=100000",
                    "MpiDefault=none",
                    "ReturnToService=2",
                    "SlurmdParameters=config_overrides",
                    "JobAcctGatherType=jobacct_gather/none",
                    "AccountingStorageType=accounting_storage/none",
                    "MinJobAge=3600",
                    "KillWait=5",
                    f"NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} State=UNKNOWN",
                    f"PartitionName=test Nodes={self.node} Default=YES MaxTime=INFINITE State=UP",
                    "",
                ]
            )
        )

    def _daemon(self, *argv):
        log = open(self.folder / "log" / f"{Path(argv[0]).name}.stdout", "ab")
        proc = subprocess.Popen(list(argv), stdout=log, stderr=subprocess.STDOUT, env=self.env, start_new_session=True)
        self.procs.append(proc)
        return proc

    def start(self, timeout: float = 60.0):
        """Start the three daemons and wait until the node is idle."""
        self._write_config()
        atexit.register(self.stop)
        m = self.folder / "munge"
        self._daemon(
            _find("munged"),
            "--foreground",
            "--force",
            f"--socket={self.socket}",
            f"--key-file={m}/munge.key",
            f"--pid-file={m}/munged.pid",
            f"--log-file={m}/munged.log",
            f"--seed-file={m}/munged.seed",
        )
        self._wait(lambda: self.socket.exists(), timeout, "munged's socket")
        self._daemon(_find("slurmctld"), "-D", "-c", "-f", str(self.conf))
        self._daemon(_find("slurmd"), "-D", "-f", str(self.conf), "-N", self.node)
        self._wait(
            lambda: "idle" in self.run("sinfo", "-h", "-o", "%T", check=False).stdout, timeout, "an idle node (sinfo)"
        )

    def _wait(self, ready, timeout, what):
        deadline = time.time() + timeout
        while time.time() < deadline:
            for proc in self.procs:
                if proc.poll() is not None:
                    raise RuntimeError(f"{proc.args[0]} exited with {proc.returncode}: " + self.logs())
            if ready():
                return
            time.sleep(0.2)
        raise TimeoutError(f"no {what} after {timeout:.0f} s: " + self.logs())

    def logs(self) -> str:
        return "\n".join(f"--- {p.name}\n{p.read_text()[-3000:]}" for p in sorted((self.folder / "log").glob("*")))

    def run(self, *argv, check=True, **kw) -> subprocess.CompletedProcess:
        """A SLURM client command (sinfo, squeue, scancel, ...) against this cluster."""
        proc = subprocess.run(
            [_find(argv[0]), *argv[1:]], env=self.env, capture_output=True, text=True, timeout=60, **kw
        )
        if check and proc.returncode != 0:
            raise RuntimeError(f"{' '.join(argv)}: {proc.stderr}")
        return proc

    def jobs(self) -> dict[str, str]:
        """{job id (array tasks as id_k): state} of every job the controller remembers."""
        out = self.run("scontrol", "show", "job", "-o", check=False).stdout
        states = {}
        for line in out.splitlines():
            fields = dict(w.split("=", 1) for w in line.split() if "=" in w)
            if "JobId" in fields:
                task = fields.get("ArrayTaskId")
                key = f"{fields['ArrayJobId']}_{task}" if task and "ArrayJobId" in fields else fields["JobId"]
                states[key] = fields.get("JobState", "?")
        return states

    def wait_drained(self, timeout: float = 600.0):
        """Wait until the queue is empty (every job ended one way or another)."""
        self._wait(lambda: not self.run("squeue", "-h", check=False).stdout.strip(), timeout, "empty queue (squeue)")

    def stop(self):
        """Stop the daemons by their PIDs (TERM, then KILL), slurmd first."""
        for proc in reversed(self.procs):
            if proc.poll() is None:
                try:
                    os.killpg(proc.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        for proc in reversed(self.procs):
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        self.procs = []
