"""The test ROS domain claim (dds_helpers.private_domain_id): concurrent processes never share a domain, and a
dead process's domain is free again. Each child claims from slot 0 in its own lock folder (TMPDIR)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import dds_helpers
import pytest

CLAIM = ("import sys; sys.path.insert(0, {here!r}); import dds_helpers; "
         "print(dds_helpers.claim_domain(0)[0], flush=True); sys.stdin.read()")


def claimer(lock_root: Path) -> tuple[subprocess.Popen[str], int]:
    """A child process holding the first free domain from slot 0; (process, its domain)."""
    env = {**os.environ, "TMPDIR": str(lock_root)}
    proc = subprocess.Popen([sys.executable, "-c", CLAIM.format(here=str(Path(__file__).parent))], env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    return proc, int(proc.stdout.readline())


def test_concurrent_processes_get_distinct_domains_and_a_killed_ones_is_free_again(tmp_path: Path) -> None:
    first, first_domain = claimer(tmp_path)
    second, second_domain = claimer(tmp_path)
    try:
        assert (first_domain, second_domain) == (dds_helpers.DOMAIN_IDS[0], dds_helpers.DOMAIN_IDS[1])
        first.send_signal(signal.SIGKILL)  # no clean-up runs: the kernel drops the lock
        first.wait(30)
        third, third_domain = claimer(tmp_path)
        try:
            assert third_domain == first_domain
        finally:
            third.kill()
            third.wait(30)
    finally:
        for proc in (first, second):
            proc.kill()
            proc.wait(30)


@pytest.mark.skipif(bool(os.environ.get(dds_helpers.DOMAIN_ID_ENV)), reason="one domain given for all")
def test_each_purpose_has_its_own_domain_and_keeps_it() -> None:
    own = dds_helpers.private_domain_id()
    other = dds_helpers.private_domain_id("test_dds_helpers")
    assert other != own and other in dds_helpers.DOMAIN_IDS and own in dds_helpers.DOMAIN_IDS
    assert (dds_helpers.private_domain_id(), dds_helpers.private_domain_id("test_dds_helpers")) == (own, other)
