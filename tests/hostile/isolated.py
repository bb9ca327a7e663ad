"""Many small hostile cases, each isolated from the suite, without an interpreter start per case.

A table of cases runs in one child interpreter, case after case. A case that crashes the child (a signal) or
outlives its time limit is recorded as such, and a new child goes on with the next case: so a crash or a hang
fails exactly the case that caused it, and a table of hundreds of cases costs one or two interpreter starts.
"""

from __future__ import annotations

import json
import os
import selectors
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Optional

# The child: runs `setup` once, then each case's code in a fresh copy of that namespace, and reports one JSON
# line before and one after each case (the line before tells the parent which case a crash belongs to).
CHILD = r"""
import json, sys, traceback
request = json.loads(sys.stdin.readline())
shared = {}
exec(compile(request["setup"], "<setup>", "exec"), shared)
for case_id, code in request["cases"]:
    print(json.dumps({"start": case_id}), flush=True)
    scope = dict(shared)
    try:
        exec(compile(code, "<case " + case_id + ">", "exec"), scope)
    except BaseException as e:
        report = {"kind": "raised", "type": type(e).__name__, "bases": [c.__name__ for c in type(e).__mro__],
                  "message": str(e)[:2000], "where": traceback.format_exc(limit=3)[-1500:]}
    else:
        report = {"kind": "returned"}
    report["id"] = case_id
    print(json.dumps(report), flush=True)
"""


@dataclass
class Outcome:
    kind: str  # "returned", "raised", "crashed" (ended by a signal or an exit), "hung" (over the time limit)
    type: str = ""
    bases: list[str] = field(default_factory=list)
    message: str = ""
    where: str = ""

    def raised(self, error: type) -> bool:
        return self.kind == "raised" and error.__name__ in self.bases

    def __str__(self) -> str:
        if self.kind == "raised":
            return f"raised {self.type}: {self.message}\n{self.where}"
        return f"{self.kind} {self.message}"


def run_table(setup: str, cases: dict[str, str], time_limit: float = 30.0) -> dict[str, Outcome]:
    """Run every case; each gets `time_limit` seconds of its own."""
    results: dict[str, Outcome] = {}
    pending = list(cases.items())
    while pending:
        _run_child(setup, pending, time_limit, results)
        pending = [(k, v) for k, v in pending if k not in results]
    return results


def _run_child(setup: str, cases: list[tuple[str, str]], time_limit: float, results: dict[str, Outcome]) -> None:
    env = dict(os.environ, PYTHONFAULTHANDLER="1")
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env=env,
    )  # fmt: skip
    assert child.stdin is not None and child.stdout is not None and child.stderr is not None
    child.stdin.write(json.dumps({"setup": setup, "cases": cases}) + "\n")
    child.stdin.close()
    selector = selectors.DefaultSelector()
    selector.register(child.stdout, selectors.EVENT_READ)
    current: Optional[str] = None
    deadline = time.monotonic() + time_limit * 4  # the setup's own allowance
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not selector.select(timeout=remaining):
                child.kill()
                child.wait()
                if current is None:
                    raise RuntimeError(f"the table's setup took over {time_limit * 4:.0f} s")
                results[current] = Outcome("hung", message=f"still running after {time_limit:.0f} s")
                return
            line = child.stdout.readline()
            if not line:  # the child is gone
                code = child.wait()
                tail = child.stderr.read()[-3000:]
                if current is None:
                    if code != 0:  # in the setup, or at the interpreter's exit after the last case
                        raise RuntimeError(f"the child failed outside any case (exit {code}):\n{tail}")
                    return
                results[current] = Outcome("crashed", message=f"exit status {code}\n{tail}")
                return
            report = json.loads(line)
            if "start" in report:
                current = report["start"]
                deadline = time.monotonic() + time_limit
                continue
            case_id = report.pop("id")
            results[case_id] = Outcome(**report)
            current = None
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        child.stdout.close()
        child.stderr.close()
