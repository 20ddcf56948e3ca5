"""Balancing by subsampling (fresh per epoch), the mirror rule, colour jitter and LPE pose jitter."""

from __future__ import annotations

import math

import numpy as np
import torch

from intentionnet_controller.augment import (
    LUMA_WEIGHTS,
    balanced_selection,
    colour_jitter,
    hue_rotation,
    lpe_pose_jitter,
    mirror,
    mirror_table,
    window_classes,
)

WORDS = ['forward', 'left', 'right', 'stop']


def test_windows_are_labelled_by_their_rarest_substantial_intention():
    windows = [np.array([0] * 8 + [1] * 2), np.array([0] * 10), np.array([0] * 9 + [2])] + [np.array([0] * 10)] * 5
    assert list(window_classes(windows, 4, min_share=0.2)[:3]) == [1, 0, 0]


def test_balanced_selection_equalises_and_resamples():
    classes = np.array([0] * 50 + [1] * 10 + [2] * 5)
    first = balanced_selection(classes, np.random.default_rng(1))
    second = balanced_selection(classes, np.random.default_rng(2))
    assert np.bincount(classes[first]).tolist() == [5, 5, 5]
    assert set(first) != set(second)
    doubled = balanced_selection(classes, np.random.default_rng(1), ratio=2.0)
    assert np.bincount(classes[doubled]).tolist() == [10, 10, 5]


def test_mirror_flips_swaps_cameras_and_intentions_and_negates_angular():
    images = torch.arange(2 * 1 * 3 * 3 * 1 * 2, dtype=torch.float).reshape(2, 1, 3, 3, 1, 2)
    intention = torch.tensor([[1], [1]])
    command = torch.tensor([[[0.5, 0.3]], [[0.5, 0.3]]])
    which = torch.tensor([True, False])
    m_images, m_intention, m_command = mirror(images, intention, command, which,
                                              mirror_table(['left', 'center', 'right']), mirror_table(WORDS))
    assert torch.equal(m_images[0, 0, 0], images[0, 0, 2].flip(-1))  # left camera = flipped right camera
    assert torch.equal(m_images[0, 0, 1], images[0, 0, 1].flip(-1))
    assert torch.equal(m_images[1], images[1])
    assert m_intention.tolist() == [[2], [1]]
    torch.testing.assert_close(m_command[:, 0], torch.tensor([[0.5, -0.3], [0.5, 0.3]]))
    assert mirror_table(WORDS).tolist() == [0, 2, 1, 3]


def test_colour_jitter_is_the_same_within_a_window():
    base = torch.rand(1, 1, 1, 3, 8, 8).expand(2, 3, 3, 3, 8, 8).clone()
    out = colour_jitter(base, {'brightness': 0.4, 'contrast': 0.4, 'saturation': 0.4, 'hue': 0.1},
                        torch.Generator().manual_seed(0))
    assert torch.allclose(out[0, 0, 0], out[0, 2, 1]) and not torch.allclose(out[0], out[1])
    assert out.min() >= 0 and out.max() <= 1


def one_adjustment_after_another(images: torch.Tensor, strength: dict[str, float],
                                 generator: torch.Generator) -> torch.Tensor:
    """The jitter's definition: brightness, contrast, saturation, then hue, each on the previous result."""
    b = images.shape[0]

    def draw(spread: float) -> torch.Tensor:
        return (1 + spread * (torch.rand(b, generator=generator) * 2 - 1)).view(b, 1, 1, 1, 1, 1)

    grey = LUMA_WEIGHTS.view(1, 1, 1, 3, 1, 1)
    x = images * draw(strength['brightness'])
    mean = (x * grey).sum(3, keepdim=True).mean((4, 5), keepdim=True)
    x = (x - mean) * draw(strength['contrast']) + mean
    luma = (x * grey).sum(3, keepdim=True)
    x = (x - luma) * draw(strength['saturation']) + luma
    angle = (torch.rand(b, generator=generator) * 2 - 1) * strength['hue'] * 2 * math.pi
    return torch.einsum('bij,btcjhw->btcihw', hue_rotation(angle), x).clamp(0, 1)


def test_colour_jitter_composes_its_four_adjustments_exactly():
    images = torch.rand(4, 2, 3, 3, 6, 5)
    strength = {'brightness': 0.4, 'contrast': 0.4, 'saturation': 0.4, 'hue': 0.1}
    composed = colour_jitter(images, strength, torch.Generator().manual_seed(5))
    stepwise = one_adjustment_after_another(images, strength, torch.Generator().manual_seed(5))
    torch.testing.assert_close(composed, stepwise, atol=1e-5, rtol=0)
    assert (composed - images).abs().max() > 0.05


def lit_pixels(image: torch.Tensor) -> np.ndarray:
    """(row, column) of the lit pixels of one (3, H, W) image."""
    return image[0].nonzero().numpy()


def test_lpe_pose_jitter_moves_each_window_as_one_by_at_most_its_bound():
    lpe = torch.zeros(16, 4, 3, 16, 16)
    lpe[:, :, :, 5, 9] = 1
    moved = lpe_pose_jitter(lpe, shift_px=1.5, yaw_deg=0.0, generator=torch.Generator().manual_seed(3))
    offsets = set()
    for window in moved:
        assert all(torch.equal(frame, window[0]) for frame in window)   # one pose error per window
        (row, col), = lit_pixels(window[0])
        assert abs(row - 5) <= 2 and abs(col - 9) <= 2
        offsets.add((row - 5, col - 9))
    assert len(offsets) > 3


def test_lpe_pose_jitter_turns_the_map_about_the_robot():
    lpe = torch.zeros(32, 1, 3, 32, 32)
    lpe[:, :, :, 1:4, 15:18] = 1                  # a blob 14 px straight ahead of the centre (16, 16)
    turned = lpe_pose_jitter(lpe, shift_px=0.0, yaw_deg=20.0, generator=torch.Generator().manual_seed(4))
    angles = []
    for window in turned:
        row, col = lit_pixels(window[0]).mean(0) + 0.5 - 16
        assert abs(math.hypot(row, col) - 14) < 1.0
        angles.append(math.degrees(math.atan2(col, -row)))
    assert max(abs(a) for a in angles) < 20 + 4 and max(angles) - min(angles) > 15


def test_lpe_pose_jitter_of_zero_leaves_the_images_as_they_are():
    lpe = torch.rand(2, 3, 3, 8, 8)
    assert lpe_pose_jitter(lpe, 0.0, 0.0) is lpe
