"""The Monte-Carlo sweep of docs/python.md, run from the document's own code on Ray tasks
(two CPUs) and serially: the same numbers."""

import re
import shutil
import tempfile

import numpy as np
import ray

from tests.conftest import ROOT


def sweep_code() -> str:
    text = (ROOT / "docs/python.md").read_text()
    m = re.search(r"<!-- test: ray sweep -->\n```python\n(.*?)```", text, re.DOTALL)
    assert m, "docs/python.md has no block marked <!-- test: ray sweep -->"
    return m.group(1)


def test_the_sweep_on_ray_equals_the_serial_run() -> None:
    scope: dict[str, object] = {}
    exec(compile(sweep_code(), "docs/python.md", "exec"), scope)  # noqa: S102 (the document's code)
    sweep, run = scope["sweep"], scope["run"]
    # Ray's socket paths must stay short: its session folder under a short /tmp folder.
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, _temp_dir=temp)
    try:
        on_ray = run(4, 32)  # type: ignore[operator]
    finally:
        ray.shutdown()
        shutil.rmtree(temp, ignore_errors=True)
    serial = np.concatenate([sweep(seed, 32) for seed in range(4)])  # type: ignore[operator]
    assert on_ray.shape == (128,)
    np.testing.assert_array_equal(on_ray, serial)
    assert np.all(on_ray < 0.5)  # every run balanced
