"""GearboxSimulator.kernel_slots: the context held around each call of the compiled
kernel, which the fleet (ros/fleet.py) sets to one semaphore with a slot per core."""

from __future__ import annotations

import threading
import time

import numpy as np

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator


class CountingSlots:
    """A real semaphore that also records how many holders it had at once."""

    def __init__(self, slots: int) -> None:
        self._semaphore = threading.BoundedSemaphore(slots)
        self._lock = threading.Lock()
        self.inside = 0
        self.most = 0
        self.entries = 0

    def __enter__(self) -> None:
        self._semaphore.acquire()
        with self._lock:
            self.inside += 1
            self.entries += 1
            self.most = max(self.most, self.inside)
        time.sleep(0.002)  # hold it a little, so that overlapping calls would show

    def __exit__(self, *exc: object) -> None:
        with self._lock:
            self.inside -= 1
        self._semaphore.release()


def test_no_more_kernels_run_at_once_than_there_are_slots_and_the_samples_stay():
    config = GearboxConfig()
    alone = GearboxSimulator(config, warmup=0.0)
    expected = [alone.advance(1024).accel for _ in range(4)]
    slots = CountingSlots(1)
    sims = [GearboxSimulator(config, warmup=0.0) for _ in range(3)]
    results: dict[int, list[np.ndarray]] = {}

    def run(i: int) -> None:
        sims[i].kernel_slots = slots
        results[i] = [sims[i].advance(1024).accel for _ in range(4)]

    threads = [threading.Thread(target=run, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert slots.entries == 12 and slots.most == 1 and slots.inside == 0
    for i in range(3):
        for got, want in zip(results[i], expected, strict=True):
            np.testing.assert_array_equal(got, want)


def test_without_slots_the_threads_do_overlap():
    """The counter above can see overlap: with three slots it does (the kernel runs
    without the GIL)."""
    config = GearboxConfig()
    slots = CountingSlots(3)
    sims = [GearboxSimulator(config, warmup=0.0) for _ in range(3)]
    barrier = threading.Barrier(3)

    def run(sim: GearboxSimulator) -> None:
        sim.kernel_slots = slots
        barrier.wait()
        for _ in range(4):
            sim.advance(1024)

    threads = [threading.Thread(target=run, args=(s,)) for s in sims]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert slots.most >= 2
