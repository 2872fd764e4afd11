"""Model files, embeddings and the metric distance."""

import threading

import numpy as np
import pytest

import spatialrel
from conftest import calls_while_ticking


def test_bundled_model_loads(model):
    assert model.resolution == 64 and model.embedding_size == 64
    assert model.distance_mean > 0 and model.parameter_count > 0
    assert model.projection.resolution == model.resolution
    assert model.path.endswith("default.srm")
    assert "conv" in model.describe()
    assert spatialrel.bundled_model_path() == model.path


def test_model_load_with_a_path(model):
    other = spatialrel.Model.load(model.path)
    assert other.distance_mean == model.distance_mean


def test_model_load_errors_name_the_file(tmp_path):
    missing = tmp_path / "missing.srm"
    with pytest.raises(spatialrel.IoError, match=f"^{missing}: "):
        spatialrel.Model.load(missing)
    garbage = tmp_path / "garbage.srm"
    garbage.write_bytes(b"not a model file, just bytes" * 10)
    with pytest.raises(spatialrel.FormatError) as info:
        spatialrel.Model.load(garbage)
    assert info.value.path == str(garbage) and str(info.value).startswith(f"{garbage}: ")


def test_embed_shapes_and_layout(model, on_top, apart):
    one = model.embed(on_top)
    assert one.shape == (64,) and one.dtype == np.float32
    many = model.embed([on_top, apart])
    assert many.shape == (2, 64) and many.flags.c_contiguous
    np.testing.assert_allclose(many[0], one, rtol=1e-5, atol=1e-5)  # float32 sums in another order
    assert not np.allclose(many[0], many[1])


def test_embed_of_projections_equals_embed_of_scenes(model, on_top, apart):
    images = spatialrel.project([on_top, apart], model.projection)
    np.testing.assert_allclose(model.embed(images), model.embed([on_top, apart]), rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(model.embed(images[1]), model.embed(apart), rtol=1e-5, atol=1e-5)
    with pytest.raises(spatialrel.DataError, match=r"\(N, 6, 64, 64\)"):
        model.embed(np.zeros((2, 6, 32, 32), dtype=np.float32))


def test_distance(model, on_top, apart):
    assert model.distance(on_top, on_top) == 0.0
    d = model.distance(on_top, apart)
    assert d > 0 and d == pytest.approx(model.distance(apart, on_top), rel=1e-6)
    e = model.embed([on_top, apart])
    assert d == pytest.approx(np.linalg.norm(e[0] - e[1]) / model.distance_mean, rel=1e-5)
    assert model.distance(e[0], e[1]) == pytest.approx(d, rel=1e-5)
    assert spatialrel.metric_distance(model, on_top, apart) == pytest.approx(d, rel=1e-9)


def test_precision_argument(model, on_top):
    fp32 = model.embed(on_top, precision="fp32")
    default = model.embed(on_top, precision=spatialrel.DEFAULT_PRECISION)
    assert fp32.shape == default.shape
    assert spatialrel.effective_precision("bf16") in (spatialrel.Precision.bf16, spatialrel.Precision.fp32)
    with pytest.raises(spatialrel.OptionsError, match="neither fp32 nor bf16"):
        model.embed(on_top, precision="fp16")


def test_embed_releases_the_gil(model, on_top, apart):
    """While embed runs in a thread, this thread keeps running Python."""
    scenes = [on_top, apart] * 32
    reference = model.embed(scenes)
    [(embeddings, ticks)] = calls_while_ticking(lambda: model.embed(scenes))
    np.testing.assert_array_equal(embeddings, reference)
    # holding the GIL, embed would leave this thread a tick or two on the
    # switches into and out of the call
    assert ticks > 5, f"the main thread ran {ticks} times during the embed"


def test_embed_in_parallel_threads_agrees(model, on_top, apart):
    scenes = [on_top, apart] * 4
    reference = model.embed(scenes)
    out = [None] * 4

    def work(k):
        out[k] = model.embed(scenes)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for result in out:
        np.testing.assert_array_equal(result, reference)
