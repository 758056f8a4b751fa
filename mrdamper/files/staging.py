"""Writing output files so that no reader ever sees a partial one."""

import contextlib
import os
import shutil
import tempfile
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it to ``path`` on
    success, remove it on any error. The previous ``path`` stays intact until
    the rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp",
                               dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp makes the file private; give it the usual permissions.
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path, text):
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


@contextlib.contextmanager
def staged_directory(path, owned):
    """Yield a new empty folder beside ``path`` to build an output in; when
    the block succeeds, move the result into ``path``; on any error remove
    it and leave ``path`` as it was.

    ``owned`` names the entries the output consists of (e.g.
    ``results.json``, ``figures``). If ``path`` does not exist or holds
    nothing but owned entries, the built folder replaces it whole (stale
    files of an earlier run go with it); otherwise only the owned entries
    in ``path`` are replaced, one rename each, and nothing else in it is
    touched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    build = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp",
                                  dir=path.parent))
    try:
        yield build
    except BaseException:
        shutil.rmtree(build, ignore_errors=True)
        raise
    os.chmod(build, 0o777 & ~_umask())
    if not path.exists() or set(os.listdir(path)) <= set(owned):
        old = None
        if path.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".old",
                                        dir=path.parent))
            os.replace(path, old / path.name)
        os.replace(build, path)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return
    try:
        for name in sorted(os.listdir(build)):
            target = path / name
            if (build / name).is_dir():
                if target.exists():
                    trash = Path(tempfile.mkdtemp(prefix=f".{name}.",
                                                  suffix=".old", dir=path))
                    os.replace(target, trash / name)
                    os.replace(build / name, target)
                    shutil.rmtree(trash, ignore_errors=True)
                else:
                    os.replace(build / name, target)
            else:
                os.replace(build / name, target)
    finally:
        shutil.rmtree(build, ignore_errors=True)


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def csv_rows(path, columns, stdout=None):
    """Write a CSV file of ``columns`` block by block: yields a function
    that appends the rows of a 2D array, every number as ``%.10g`` writes
    it (:func:`mrdamper.files.csvtext.g_strings`). The file is written
    under a temporary name and renamed when the block succeeds; ``path``
    ``-`` writes to ``stdout`` (``sys.stdout`` by default) as the rows
    come."""
    import sys
    import numpy as np
    from mrdamper.files.csvtext import csv_blocks, g_strings

    def writer(emit):
        def write(rows):
            rows = np.asarray(rows, dtype=float)
            if rows.ndim != 2:
                raise ValueError(f"rows must be a 2D array, not "
                                 f"{rows.ndim}D")
            for block in csv_blocks(rows.T, g_strings):
                emit(block)
        return write

    header = ",".join(columns) + "\n"
    if str(path) == "-":
        stream = stdout or sys.stdout
        stream.write(header)
        yield writer(lambda block: stream.write(block.decode("ascii")))
        stream.flush()
        return
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as stream:
            stream.write(header.encode("utf-8"))
            yield writer(stream.write)


def available_memory():
    """Bytes of memory available to a new allocation of this process, or
    None where nothing tells: the least of the machine's (Linux's
    MemAvailable, else the free pages), what is left of an address-space
    cap (``ulimit -v``, ``prlimit --as``) and what is left of its control
    group's ``memory.max``."""
    found = [_machine_memory(), _address_space_left(), _cgroup_memory_left()]
    found = [f for f in found if f is not None]
    return min(found) if found else None


def _machine_memory():
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


def _address_space_left():
    """RLIMIT_AS less the process's virtual size, or None uncapped."""
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft == resource.RLIM_INFINITY:
            return None
        with open("/proc/self/statm", encoding="ascii") as statm:
            size = int(statm.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
        return max(0, soft - size)
    except (ImportError, OSError, ValueError, IndexError):
        return None


def _cgroup_memory_left():
    """The control group's (v2) memory.max less its memory.current, or
    None without a limit."""
    try:
        with open("/proc/self/cgroup", encoding="ascii") as cgroup:
            path = next(line.split(":", 2)[2].strip() for line in cgroup
                        if line.startswith("0::"))
        folder = os.path.join("/sys/fs/cgroup", path.lstrip("/"))
        with open(os.path.join(folder, "memory.max"), encoding="ascii") as f:
            limit = f.read().strip()
        if limit == "max":
            return None
        with open(os.path.join(folder, "memory.current"),
                  encoding="ascii") as f:
            return max(0, int(limit) - int(f.read().strip()))
    except (OSError, ValueError, StopIteration, IndexError):
        return None
