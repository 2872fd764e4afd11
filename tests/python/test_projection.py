"""The projection rho and its backward pass."""

import numpy as np
import pytest

import spatialrel


def test_project_returns_six_views_of_the_resolution(on_top):
    images = spatialrel.project(on_top, resolution=32)
    assert images.shape == (6, 32, 32) and images.dtype == np.float32 and images.flags.c_contiguous
    # object pixels are depth + the bias (100), empty ones 0; every channel has its object
    for channel in range(6):
        values = images[channel][images[channel] > 0]
        assert values.size > 0 and values.min() >= 100.0
    default = spatialrel.project(on_top)
    assert default.shape == (6, 100, 100)


def test_project_matches_the_projector_and_the_batch(on_top, apart):
    projector = spatialrel.Projector(resolution=40, depth_bias=50.0)
    projection = projector.project(on_top)
    assert projection.resolution == 40
    np.testing.assert_array_equal(projection.images, spatialrel.project(on_top, resolution=40, depth_bias=50.0))
    np.testing.assert_array_equal(np.asarray(projection), projection.images)
    batch = spatialrel.project([on_top, apart, on_top], resolution=40, depth_bias=50.0)
    assert batch.shape == (3, 6, 40, 40)
    np.testing.assert_array_equal(batch[0], projection.images)
    np.testing.assert_array_equal(batch[1], projector.project_images(apart))
    np.testing.assert_array_equal(batch[2], batch[0])
    assert projection.world_points.shape == (sum(projection.object_sizes), 3)


def test_top_view_puts_higher_points_nearer(on_top):
    images = spatialrel.project(on_top, resolution=64)
    # U0 (channels 0, 1): depth = H - 1 - z', so the top box (object 1, higher) has smaller values
    top = images[1][images[1] > 0].min()
    base = images[0][images[0] > 0].min()
    assert top < base


def test_project_backward_depth_gradient(on_top):
    projection = spatialrel.project(on_top, resolution=48, tape=True)
    grad = np.zeros((6, 48, 48), dtype=np.float32)
    grad[1] = 1.0  # dL/dU = 1 on the top view of object 1 only
    g = spatialrel.project_backward(on_top, projection, grad)
    assert g.translation.shape == (2, 3) and g.rotation.shape == (2, 4)
    assert g.world_points.shape == (len(on_top.objects[0]) + len(on_top.objects[1]), 3)
    # a constant gradient has no image-axis part; along the depth axis each
    # occupied pixel gives dL/dz' = -1 at its winning point, times the scale s
    # (the image-axis estimate of a constant cancels up to float rounding)
    pixels = np.count_nonzero(projection.images[1])
    expected = -projection.scale * pixels
    np.testing.assert_allclose(g.translation[1], [0, 0, expected], rtol=1e-6, atol=1e-6 * abs(expected))
    np.testing.assert_allclose(g.translation[0], 0, atol=1e-9)
    # linear in the gradient, and the same through a Projector
    g2 = spatialrel.project_backward(on_top, projection, 2 * grad.ravel())
    np.testing.assert_allclose(g2.translation, 2 * g.translation, rtol=1e-6)
    g3 = spatialrel.Projector(resolution=48).backward(on_top, projection, grad)
    np.testing.assert_array_equal(g3.translation, g.translation)
    np.testing.assert_array_equal(g3.rotation, g.rotation)


def test_project_backward_refuses_a_gradient_of_the_wrong_size(on_top):
    projection = spatialrel.project(on_top, resolution=32, tape=True)
    with pytest.raises(spatialrel.DataError, match="image gradient has 100 values"):
        spatialrel.project_backward(on_top, projection, np.zeros(100, dtype=np.float32))


def test_projection_options_are_validated(on_top):
    with pytest.raises(spatialrel.OptionsError, match="resolution"):
        spatialrel.project(on_top, resolution=2)
    with pytest.raises(spatialrel.OptionsError, match="kernel"):
        spatialrel.Projector(gradient_kernel="sobel", gradient_kernel_size=5)
    options = spatialrel.ProjectionOptions(resolution=24, gradient_kernel=spatialrel.GradientKernel.sobel,
                                           gradient_kernel_size=3)
    assert spatialrel.project(on_top, options).shape == (6, 24, 24)
    assert "resolution=24" in repr(options)
    with pytest.raises(TypeError, match="expected int"):
        spatialrel.ProjectionOptions(resolution="large")
    with pytest.raises(TypeError, match="options must be a ProjectionOptions, not RelationOptions"):
        spatialrel.project(on_top, spatialrel.RelationOptions())


def test_project_batch_error_names_the_scene(on_top):
    with pytest.raises(spatialrel.DataError, match="item 1 of the scenes is a str"):
        spatialrel.project([on_top, "not a scene"])


def test_metric_span_keeps_absolute_size(on_top):
    # each scene at its own scale: the scene and its double give the same
    # images; at a metric span they differ, and the scale is (H - 2) / span
    world = [on_top.world_points(i) for i in range(2)]
    double = spatialrel.Scene(2.0 * world[0], 2.0 * world[1])
    same = spatialrel.Scene(world[0], world[1])
    own = spatialrel.Projector(resolution=32, extent_quantum=0.0)
    np.testing.assert_array_equal(own.project_images(same), own.project_images(double))
    metric = spatialrel.Projector(resolution=32, metric_span=0.6)
    assert metric.project(same).scale == pytest.approx(30 / 0.6, rel=1e-6)
    assert not np.array_equal(metric.project_images(same), metric.project_images(double))
    with pytest.raises(spatialrel.OptionsError, match="metric_span"):
        spatialrel.Projector(metric_span=-1.0)
