"""Batches equal one-by-one calls; the GIL is released during the kernel loop."""

import threading
import time

import numpy as np

import hmd
from helpers import random_chain, random_joints


def test_ik_batch_equals_one_by_one():
    rng = np.random.default_rng(7)
    chain = random_chain(rng)
    q = random_joints(rng, 4, n=12).reshape(3, 4, 3, 2, 4)
    targets = chain.fk(q)
    targets[1, 2, 0, 0, 0, 0] = np.nan  # a bad entry does not disturb the others
    joints, status = chain.ik(targets)
    assert joints.shape == (3, 4, 2, 3, 2, 4) and status.shape == (3, 4, 2)
    for i in np.ndindex(3, 4):
        j1, s1 = chain.ik(targets[i])
        np.testing.assert_array_equal(joints[i], j1)
        np.testing.assert_array_equal(status[i], s1)
    assert not hmd.valid(status[1, 2]).any()
    others = np.delete(status.reshape(12, 2), 6, axis=0)
    assert np.all(others & (hmd.REACHABLE | hmd.FINITE) == hmd.REACHABLE | hmd.FINITE)


def test_fk_and_conversions_batch_equal_one_by_one():
    rng = np.random.default_rng(8)
    chain = random_chain(rng)
    q = random_joints(rng, 3, n=6).reshape(2, 3, 3, 2, 3)
    targets = chain.fk(q)
    poses = hmd.pose_derivatives_from_hyper_state(targets)
    assert poses.shape == (2, 3, 3, 4, 4)
    back = hmd.hyper_state_from_pose_derivatives(poses)
    for i in np.ndindex(2, 3):
        np.testing.assert_array_equal(targets[i], chain.fk(q[i]))
        np.testing.assert_array_equal(poses[i], hmd.pose_derivatives_from_hyper_state(targets[i]))
        np.testing.assert_array_equal(back[i], hmd.hyper_state_from_pose_derivatives(poses[i]))
    np.testing.assert_allclose(back, targets, atol=1e-12)


def test_gil_is_released_during_ik():
    # While a worker thread is inside one long ik call, the main thread keeps running
    # Python code; with the GIL held it could not run at all during the kernel loop.
    rng = np.random.default_rng(9)
    chain = random_chain(rng)
    targets = chain.fk(random_joints(rng, 9, n=1000))
    targets = np.concatenate([targets] * 20)  # 2e4 order-8 targets
    window = {}

    def work():
        window["start"] = time.perf_counter()
        chain.ik(targets, check=False)
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    start, end = window["start"], window["end"]
    assert end - start > 0.05, "the call is too short to test"
    # Ticks in the middle half of the call (conversions are before and after it).
    lo, hi = start + 0.25 * (end - start), end - 0.25 * (end - start)
    inside = sum(lo < t < hi for t in ticks)
    assert inside > 100, f"main thread ran {inside} times during {end - start:.3f} s of ik"


def test_ctrl_c_interrupts_a_long_batch():
    # The GIL is taken back every 2^14 targets to check for signals: a KeyboardInterrupt
    # during a batch of 6 such stretches stops it after about one.
    import _thread

    rng = np.random.default_rng(10)
    chain = random_chain(rng)
    targets = chain.fk(random_joints(rng, 4, n=6 * 2**14))
    t0 = time.perf_counter()
    chain.ik(targets)
    full = time.perf_counter() - t0
    timer = threading.Timer(0.01, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    try:
        chain.ik(targets)
        raise AssertionError("ik finished without KeyboardInterrupt")
    except KeyboardInterrupt:
        interrupted = time.perf_counter() - t0
    finally:
        timer.join()
    assert interrupted < 0.75 * full, (interrupted, full)
