"""The unfiltered PNG writer: files any PNG reader decodes to the same pixels."""

import io

import numpy as np
import pytest
from PIL import Image

from bench.png import png_bytes


def _decoded(data: bytes) -> Image.Image:
    return Image.open(io.BytesIO(data))


def test_opaque_image_is_written_as_rgb_with_its_pixels():
    rng = np.random.default_rng(0)
    rgba = rng.integers(0, 256, size=(7, 11, 4), dtype=np.uint8)
    rgba[..., 3] = 255
    img = _decoded(png_bytes(rgba))
    assert img.mode == "RGB" and img.size == (11, 7)
    np.testing.assert_array_equal(np.asarray(img), rgba[..., :3])


def test_transparent_pixels_keep_the_alpha_channel():
    rgba = np.full((3, 5, 4), 200, dtype=np.uint8)
    rgba[1, 2, 3] = 0
    img = _decoded(png_bytes(rgba))
    assert img.mode == "RGBA"
    np.testing.assert_array_equal(np.asarray(img), rgba)


def test_resolution_is_recorded():
    dpi = _decoded(png_bytes(np.zeros((2, 2, 3), dtype=np.uint8), dpi=110)).info["dpi"]
    assert dpi == pytest.approx((110, 110), abs=0.01)


@pytest.mark.parametrize("bad", [np.zeros((2, 2), np.uint8), np.zeros((2, 2, 2), np.uint8),
                                 np.zeros((2, 2, 3), np.float64), np.zeros((0, 2, 3), np.uint8)])
def test_other_arrays_are_refused(bad):
    with pytest.raises(ValueError, match="uint8 image"):
        png_bytes(bad)
