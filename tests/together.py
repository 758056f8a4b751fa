"""Two processes that compile the same thing at once: a script that
prepares, forks two workers, releases them together (a barrier) and
prints the numba disk-cache hits each had, and its runner."""

import json
import subprocess
import sys
import textwrap

SCRIPT = """
import json, multiprocessing
{prepare}
context = multiprocessing.get_context("fork")
barrier, hits = context.Barrier(2), context.Queue()

def take():
    barrier.wait()                  # both at once
    dispatcher = ({take})
    hits.put(sum(dispatcher._cache_hits.values()))

workers = [context.Process(target=take) for _ in range(2)]
for w in workers:
    w.start()
for w in workers:
    w.join()
print(json.dumps(sorted(hits.get() for _ in workers)))
"""


def cache_hits_of_two_at_once(prepare, take, env=None):
    """Run ``prepare`` (statements), then the expression ``take`` (which
    compiles and gives a dispatcher) in two forked processes released
    together; the numba disk-cache hits of each, sorted (``[0, 1]``: one
    compiled, the other loaded what it cached)."""
    script = SCRIPT.format(prepare=textwrap.dedent(prepare).strip(),
                           take=take)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True,
                          text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])
