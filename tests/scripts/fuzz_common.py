"""What every fuzzer of the three tools checks of one command's outcome (fuzz_cli.py, fuzz_tools.py).

The promises (docs/robustness.md): no signal, the expected exit status (0 or 2 where either is right),
exit 2 always with a message that names what was wrong, and only numbers in JSON results.
"""

import math


def exit_problems(rc, expect, err, mention):
    """Problems of an exit status `rc` with stderr `err`; `expect` None accepts 0 and 2."""
    problems = []
    if rc < 0:
        problems.append("killed by signal %d" % -rc)
    elif expect is None:
        if rc not in (0, 2):
            problems.append("exit %d, expected 0 or 2" % rc)
    elif rc != expect:
        problems.append("exit %d, expected %d" % (rc, expect))
    if rc == 2:
        if not err.strip():
            problems.append("exit 2 without a message on stderr")
        elif mention and mention.lower() not in err.lower():
            problems.append("stderr does not name %r" % mention)
    return problems


def finite_json(x, null_ok=False):
    """True when every number in the parsed JSON `x` is finite (and, unless null_ok, none is null)."""
    if isinstance(x, dict):
        return all(finite_json(v, null_ok) for v in x.values())
    if isinstance(x, list):
        return all(finite_json(v, null_ok) for v in x)
    if isinstance(x, float):
        return math.isfinite(x)
    return null_ok or x is not None
