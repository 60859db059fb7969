#!/usr/bin/python3
"""readme_test.py README BUILD_DIR: runs every ```sh and ```python example of
the README as written, in order, in one scratch folder (so later examples
use the files earlier ones made), with build/ pointing at BUILD_DIR and its
bin/ on PATH. Blocks preceded by `<!-- readme-test: skip: why -->` are not
run (the Quick start itself, Docker, installing into the system); ```cpp
blocks are fragments and are not run. The one substitution: the port 50051
becomes a free port, so the service example cannot meet another server.
Servers an example starts in the background are stopped at the end."""
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time

FENCE = re.compile(r"^```(\w*)\s*$")


def blocks(text):
    """(line, language, code, skip reason or None) of every fenced block."""
    lines = text.splitlines()
    out, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m or not m.group(1):
            i += 1
            continue
        start, lang = i, m.group(1)
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        before = next((l for l in reversed(lines[:start]) if l.strip()), "")
        skip = None
        if before.startswith("<!-- readme-test: skip"):
            skip = before[len("<!-- readme-test: skip"):].strip(" :->")
        out.append((start + 1, lang, "\n".join(lines[start + 1:j]), skip))
        i = j + 1
    return out


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main():
    readme, build = sys.argv[1], os.path.abspath(sys.argv[2])
    text = open(readme).read()
    port = str(free_port())
    work = tempfile.mkdtemp(prefix="ogskel_readme.")
    os.symlink(build, os.path.join(work, "build"))
    env = dict(os.environ, PATH=os.path.join(build, "bin") + os.pathsep + os.environ["PATH"],
               PYTHONPATH=os.path.join(build, "python"), PYTHONDONTWRITEBYTECODE="1")
    sessions, ran, skipped, failed = [], 0, 0, 0
    try:
        for line, lang, code, skip in blocks(text):
            if lang not in ("sh", "python"):
                print("line %d: ```%s: not run (a fragment)" % (line, lang))
                skipped += 1
                continue
            if skip is not None:
                print("line %d: ```%s: skipped (%s)" % (line, lang, skip))
                skipped += 1
                continue
            code = code.replace("50051", port)
            cmd = (["bash", "-e", "-o", "pipefail", "-c", code] if lang == "sh"
                   else ["/usr/bin/python3", "-c", code])
            # Output to a file, not a pipe: a server the block leaves running
            # keeps its copy of the descriptor open.
            with tempfile.TemporaryFile() as log:
                proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
                sessions.append(proc.pid)
                try:
                    proc.wait(timeout=600)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
                    proc.returncode = -1
                log.seek(0)
                out = log.read()
            ran += 1
            status = "ok" if proc.returncode == 0 else "FAILED (exit %d)" % proc.returncode
            print("line %d: ```%s: %s" % (line, lang, status), flush=True)
            if proc.returncode != 0:
                failed += 1
                print("---- block ----\n%s\n---- output ----\n%s" % (code, out.decode(errors="replace")))
    finally:
        for pgid in sessions:  # the background servers of the service example
            try:
                os.killpg(pgid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        time.sleep(0.5)
        for pgid in sessions:
            try:
                os.killpg(pgid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        subprocess.run(["rm", "-rf", work])
    print("%d passed, %d failed, %d skipped" % (ran - failed, failed, skipped))
    sys.exit(1 if failed or ran == 0 else 0)


if __name__ == "__main__":
    main()
