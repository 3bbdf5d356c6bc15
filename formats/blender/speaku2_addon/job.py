# One speaku2 run in the background: its progress (speaku2 draws its bar only on a terminal, so
# on Linux and macOS its stderr is a pseudo-terminal), its messages, and a cancel that lets it
# clean up (speaku2 removes its temporary files on SIGTERM and writes no half a set of files).
import os
import re
import subprocess
import time

try:
    import pty
except ImportError:  # Windows: no progress bar, the elapsed time instead
    pty = None

# speaku2's one-file bar (apps/pipeline/src/progress.cpp): "NAME [####....]  42%  stage  0:03".
_BAR = re.compile(r"\[[#.]+\]\s+(\d+)%\s+(.*?)(?:\s{2,}\S+)?\s*$")
CANCEL_WAIT_SEC = 5.0


class Job:
    def __init__(self, command):
        self.command = command
        self.fraction = 0.0
        self.stage = "starting"
        self.started = time.monotonic()
        self.returncode = None
        self.cancelled = False
        self.history = []  # (fraction, stage) as speaku2's bar changed
        self._err = b""
        self._out = b""
        self._master = None
        stderr = subprocess.PIPE
        if pty is not None:
            self._master, slave = pty.openpty()
            stderr = slave
        try:
            self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                            stderr=stderr)
        finally:
            if self._master is not None:
                os.close(slave)
        os.set_blocking(self.process.stdout.fileno(), False)
        self._err_fd = self._master if self._master is not None else self.process.stderr.fileno()
        os.set_blocking(self._err_fd, False)

    def _read(self, fd):
        data = b""
        while True:
            try:
                chunk = os.read(fd, 65536)
            except BlockingIOError:
                break
            except OSError:  # the pty's other side is closed: the process ended
                break
            if not chunk:
                break
            data += chunk
        return data

    def _drain(self):
        self._out += self._read(self.process.stdout.fileno())
        new = self._read(self._err_fd)
        if not new:
            return
        # Every bar speaku2 drew since the last poll goes into the history; the last gives the
        # progress. speaku2 starts each bar with \r, so the text after the last \r or \n is read
        # again at the next poll, whole by then if this read cut it.
        start = max(self._err.rfind(b"\r"), self._err.rfind(b"\n")) + 1
        self._err += new
        for segment in re.split(rb"[\r\n]", self._err[start:]):
            m = _BAR.search(segment.decode("utf-8", "replace"))
            if m:
                self.fraction, self.stage = int(m.group(1)) / 100.0, m.group(2).strip() or self.stage
                if not self.history or self.history[-1] != (self.fraction, self.stage):
                    self.history.append((self.fraction, self.stage))

    def poll(self):
        """Reads what speaku2 wrote; its exit code once it has ended, else None."""
        self._drain()
        if self.returncode is None:
            code = self.process.poll()
            if code is not None:
                self._drain()
                self._close()
                self.returncode = code
        return self.returncode

    def wait(self):
        while self.poll() is None:
            time.sleep(0.05)
        return self.returncode

    def cancel(self):
        """Asks speaku2 to stop (SIGTERM), then kills it if it does not within CANCEL_WAIT_SEC."""
        self.cancelled = True
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(CANCEL_WAIT_SEC)
            except subprocess.TimeoutExpired:
                self.process.kill()
        return self.wait()

    def _close(self):
        if self._master is not None:
            os.close(self._master)
            self._master = None
        self.process.stdout.close()
        if self.process.stderr is not None:
            self.process.stderr.close()

    def elapsed(self):
        return time.monotonic() - self.started

    def stdout_lines(self):
        return [l for l in self._out.decode("utf-8", "replace").splitlines() if l.strip()]

    def messages(self):
        """speaku2's messages on stderr without its progress bar."""
        out = []
        for segment in re.split(r"[\r\n]", self._err.decode("utf-8", "replace")):
            text = segment.strip()
            if text and not _BAR.search(text):
                out.append(text)
        return out
