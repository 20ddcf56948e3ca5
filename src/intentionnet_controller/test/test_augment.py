"""Balancing by subsampling (fresh per epoch) and the mirror rule."""

from __future__ import annotations

import math

import numpy as np
import torch

from intentionnet_controller.augment import (
    LUMA_WEIGHTS,
    balanced_selection,
    colour_jitter,
    hue_rotation,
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
