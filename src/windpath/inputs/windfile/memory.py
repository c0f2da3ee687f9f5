"""How much memory this machine has, and refusing work that would not fit in it.

An operation sized from a file (reading a grid, building a plan) estimates its bytes from the
shapes and dtypes before it allocates anything, and is refused with a one-line
:class:`~windpath.errors.DataError` that states the estimate and the machine's memory, rather
than failing later with a MemoryError or swapping the machine to a halt.

The memory counted as available is the kernel's ``MemAvailable`` (free memory plus caches it
can drop), lowered to the room left under a cgroup (container) limit when there is one; on a
system without ``/proc/meminfo`` it is the physical memory (``os.sysconf``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from windpath.errors import DataError

__all__ = ["MachineMemory", "check_fits", "format_bytes", "machine_memory"]

GB = 1e9


@dataclass(frozen=True)
class MachineMemory:
    """Memory of this machine, bytes: ``available`` (what a new allocation can use) and ``total``."""

    available: int
    total: int


def _meminfo() -> dict[str, int]:
    out = {}
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            key, _, rest = line.partition(":")
            parts = rest.split()
            if parts and parts[0].isdigit():
                out[key] = int(parts[0]) * (1024 if parts[1:] == ["kB"] else 1)
    except (OSError, ValueError, IndexError):
        return {}
    return out


def _cgroup_room() -> int | None:
    """Bytes left under a cgroup v2 or v1 memory limit, or None when unlimited or unknown."""
    for limit_file, usage_file in (
        ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
        ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes"),
    ):
        try:
            limit = Path(limit_file).read_text().strip()
            usage = int(Path(usage_file).read_text().strip())
        except (OSError, ValueError):
            continue
        if limit == "max" or not limit.isdigit() or int(limit) >= 1 << 60:
            return None
        return max(int(limit) - usage, 0)
    return None


def machine_memory() -> MachineMemory:
    """The memory available to a new allocation and the machine's total, bytes."""
    info = _meminfo()
    total = info.get("MemTotal")
    available = info.get("MemAvailable")
    if total is None:
        try:
            total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            total = 0
    if available is None:
        try:
            available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            available = total
    room = _cgroup_room()
    if room is not None:
        available = min(available, room)
    return MachineMemory(available=int(available), total=int(total))


def format_bytes(n: float) -> str:
    """``37 GB`` / ``1.4 GB`` / ``350 MB`` (decimal units)."""
    if n >= 10 * GB:
        return f"{n / GB:.0f} GB"
    if n >= GB:
        return f"{n / GB:.1f} GB"
    return f"{max(n, 0) / 1e6:.0f} MB"


def check_fits(need_bytes: float, what: str, fix: str, memory: MachineMemory | None = None) -> None:
    """DataError when ``need_bytes`` exceeds the available memory.

    Args:
        need_bytes: the estimate.
        what: the work, for the message ("reading u and v of 50000 x 50000 points").
        fix: what the user can change ("select a region or a coarser file").
        memory: the machine's memory (default: :func:`machine_memory`).
    """
    memory = machine_memory() if memory is None else memory
    if memory.available > 0 and need_bytes > memory.available:
        raise DataError(
            f"{what} needs about {format_bytes(need_bytes)}, more than the {format_bytes(memory.available)} "
            f"this machine has available (of {format_bytes(memory.total)}); {fix}"
        )
