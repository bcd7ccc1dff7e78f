"""The job feed of bench reproduce (bench/priority_feed.py): most urgent first, never more
than its limit in the pool, and each job's own outcome."""

from concurrent.futures import CancelledError, Future, ThreadPoolExecutor

import pytest

from bench.priority_feed import PriorityFeed


class HeldPool:
    """A pool whose jobs run only when the test finishes them, oldest first."""

    def __init__(self, refuse: Exception | None = None):
        self.jobs: list[tuple[Future, object, tuple]] = []
        self.refuse = refuse

    def submit(self, fn, *args) -> Future:
        if self.refuse is not None:
            raise self.refuse
        job: Future = Future()
        self.jobs.append((job, fn, args))
        return job

    def in_pool(self) -> int:
        return sum(not job.done() for job, _, _ in self.jobs)

    def finish_next(self) -> None:
        job, fn, args = next(j for j in self.jobs if not j[0].done())
        job.set_running_or_notify_cancel()
        try:
            job.set_result(fn(*args))
        except Exception as exc:
            job.set_exception(exc)


def test_jobs_go_to_the_pool_lowest_priority_first_in_given_order_among_equals():
    pool, ran = HeldPool(), []
    feed = PriorityFeed(pool.submit, in_flight=1)
    for priority, name in [(0, "first"), (2, "variant"), (1, "comparison a"), (0, "case"),
                           (1, "comparison b")]:
        feed.submit(priority, ran.append, name)
    while pool.in_pool():
        pool.finish_next()
    assert ran == ["first", "case", "comparison a", "comparison b", "variant"]


def test_never_more_jobs_in_the_pool_than_in_flight():
    pool = HeldPool()
    feed = PriorityFeed(pool.submit, in_flight=3)
    futures = [feed.submit(0, abs, -i) for i in range(10)]
    seen = []
    while pool.in_pool():
        seen.append(pool.in_pool())
        pool.finish_next()
    assert max(seen) == 3 and [f.result() for f in futures] == list(range(10))


def test_a_job_that_raises_fails_its_own_future_only():
    pool = HeldPool()
    feed = PriorityFeed(pool.submit, in_flight=1)
    bad, good = feed.submit(0, int, "not a number"), feed.submit(0, int, "7")
    while pool.in_pool():
        pool.finish_next()
    with pytest.raises(ValueError):
        bad.result()
    assert good.result() == 7


def test_a_pool_that_refuses_fails_every_job_with_its_error():
    feed = PriorityFeed(HeldPool(refuse=RuntimeError("cannot schedule new futures after shutdown")).submit, 2)
    futures = [feed.submit(0, abs, -1) for _ in range(4)]
    for f in futures:
        with pytest.raises(RuntimeError, match="after shutdown"):
            f.result(timeout=1)


def test_a_job_cancelled_while_it_waits_never_reaches_the_pool():
    pool = HeldPool()
    feed = PriorityFeed(pool.submit, in_flight=1)
    feed.submit(0, abs, -1)
    waiting = feed.submit(0, abs, -2)
    assert waiting.cancel()
    pool.finish_next()
    assert len(pool.jobs) == 1


def test_a_job_the_pool_cancels_raises_cancelled():
    pool = HeldPool()
    feed = PriorityFeed(pool.submit, in_flight=1)
    future = feed.submit(0, abs, -1)
    assert pool.jobs[0][0].cancel()                   # as shutdown(cancel_futures=True) does
    with pytest.raises(CancelledError):
        future.result(timeout=1)


def test_jobs_run_on_a_real_pool_and_return_their_results():
    with ThreadPoolExecutor(2) as pool:
        feed = PriorityFeed(pool.submit, in_flight=3)
        futures = [feed.submit(i % 3, pow, i, 2) for i in range(50)]
        assert [f.result(timeout=10) for f in futures] == [i * i for i in range(50)]
