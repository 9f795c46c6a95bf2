"""Start-up of the one-line commands, each as a process (issue 20: under 1 s), best of 5.

What a user waits for: the interpreter, the imports the command needs and the answer.
Heavy stacks (identification, scipy.signal, the simulators, the toolpaths) load lazily;
pint's parsed unit definitions come from its own disk cache after the first run.
"""

from __future__ import annotations

import subprocess
import sys
import time

COMMANDS = {
    "magclamp --help": ["--help"],
    "magclamp stiffness": ["stiffness", "--force", "43.51N", "--displacement", "3mm",
                           "--mass", "0.67kg"],
    "magclamp parameters": ["parameters", "--panel", "3mm"],
    "magclamp paper": ["paper"],
}  # fmt: skip


def main() -> None:
    exe = [sys.executable, "-c", "import sys; from magclamp.cli import main; sys.exit(main())"]
    subprocess.run([*exe, "parameters", "--panel", "3mm"], capture_output=True, check=True)
    bare = []
    for _ in range(5):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        bare.append(time.perf_counter() - t0)
    print("start-up of one-line commands as processes, best of 5 (goal < 1 s)")
    print(f"  python -c pass (the interpreter alone)   {min(bare) * 1e3:7.0f} ms")
    for name, args in COMMANDS.items():
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            subprocess.run([*exe, *args], capture_output=True, check=True)
            times.append(time.perf_counter() - t0)
        print(f"  {name:40s} {min(times) * 1e3:7.0f} ms")


if __name__ == "__main__":
    main()
