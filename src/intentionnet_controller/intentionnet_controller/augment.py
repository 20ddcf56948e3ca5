"""Training-time data rules: intention balancing by subsampling, the mirror augmentation, colour jitter and the
LPE pose jitter."""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812 - the usual name
from torch import Tensor

MIRRORED = {'left': 'right', 'right': 'left'}


def window_classes(intentions: list[np.ndarray], n_classes: int, min_share: float) -> np.ndarray:
    """Label each window by its globally rarest intention covering at least min_share of its frames."""
    counts = np.bincount(np.concatenate(intentions).astype(np.int64), minlength=n_classes)
    rarity = np.argsort(counts, kind='stable')  # rarest first
    labels = []
    for window in intentions:
        share = np.bincount(window.astype(np.int64), minlength=n_classes) / max(len(window), 1)
        present = [k for k in rarity if share[k] >= min_share and share[k] > 0]
        labels.append(present[0] if present else int(np.argmax(share)))
    return np.asarray(labels, dtype=np.int64)


def balanced_selection(classes: np.ndarray, rng: np.random.Generator, ratio: float = 1.0) -> np.ndarray:
    """Subsample every class to at most ratio x the smallest class present; a fresh draw on every call."""
    present = [k for k in np.unique(classes)]
    if not present:
        return np.zeros(0, dtype=np.int64)
    smallest = min(int((classes == k).sum()) for k in present)
    quota = max(1, int(math.floor(smallest * ratio)))
    chosen = []
    for k in present:
        members = np.flatnonzero(classes == k)
        chosen.append(rng.choice(members, size=min(quota, members.size), replace=False))
    return np.sort(np.concatenate(chosen))


def mirror_table(names: list[str]) -> np.ndarray:
    """Index map that swaps left and right names (cameras or intentions), leaving the others."""
    return np.asarray([names.index(MIRRORED.get(name, name)) if MIRRORED.get(name, name) in names else i
                       for i, name in enumerate(names)], dtype=np.int64)


def mirror_inputs(images: Tensor, intention: Tensor, camera_index: Tensor,
                  intention_index: Tensor | None) -> tuple[Tensor, Tensor]:
    """The scene seen in a mirror, as training and mirror-averaged inference both define it: images
    (..., cameras, 3, H, W) flipped with the left and right cameras swapped; DLM intention indices swapped by
    `intention_index`, or, when it is None, LPE images (..., 3, H, W) flipped like the cameras."""
    mirrored = images.flip(-1).index_select(-4, camera_index)
    return mirrored, intention.flip(-1) if intention_index is None else intention_index[intention]


def mirror(images: Tensor, intention: Tensor, command: Tensor, which: Tensor, camera_table: np.ndarray,
           intention_table: np.ndarray | None) -> tuple[Tensor, Tensor, Tensor]:
    """For the windows in `which`: flip images, swap left/right cameras and intentions, negate angular.

    images (B, T, cameras, 3, H, W); intention (B, T) indices or LPE images (B, T, 3, H, W) when the
    table is None (an LPE image is flipped like the cameras); command (B, T, 2)."""
    if not bool(which.any()):
        return images, intention, command
    images, intention, command = images.clone(), intention.clone(), command.clone()
    cams = torch.as_tensor(camera_table, device=images.device)
    table = None if intention_table is None else torch.as_tensor(intention_table, device=intention.device)
    images[which], intention[which] = mirror_inputs(images[which], intention[which], cams, table)
    command[which, :, 1] = -command[which, :, 1]
    return images, intention, command


_RGB_TO_YIQ = torch.tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]])
LUMA_WEIGHTS = torch.tensor([0.299, 0.587, 0.114])


def hue_rotation(angle: Tensor) -> Tensor:
    """(B,) radians -> (B, 3, 3) RGB matrices turning the hue: a rotation of the chroma plane of YIQ, luma kept."""
    rotation = torch.zeros(angle.shape[0], 3, 3)
    rotation[:, 0, 0] = 1
    rotation[:, 1, 1], rotation[:, 1, 2] = torch.cos(angle), -torch.sin(angle)
    rotation[:, 2, 1], rotation[:, 2, 2] = torch.sin(angle), torch.cos(angle)
    return torch.linalg.inv(_RGB_TO_YIQ) @ rotation @ _RGB_TO_YIQ


def colour_jitter(images: Tensor, strength: dict[str, float], generator: torch.Generator | None = None) -> Tensor:
    """Brightness, contrast, saturation and hue drawn once per window, the same for its frames and cameras.

    All four are linear in RGB, so they compose into one 3x3 matrix per window plus one grey offset per image
    (contrast pulls towards the image's mean grey) and take a single pass over the pixels, where one pass per
    adjustment cost a quarter of a training step. images (B, T, cameras, 3, H, W) in [0, 1]."""
    b = images.shape[0]

    def draw(spread: float) -> Tensor:
        return 1 + spread * (torch.rand(b, generator=generator) * 2 - 1)

    brightness, contrast, saturation = (draw(strength[k]) for k in ('brightness', 'contrast', 'saturation'))
    # Saturation: s x + (1 - s) luma(x), luma(x) = grey . x on every channel.
    matrix = saturation.view(b, 1, 1) * torch.eye(3) + (1 - saturation).view(b, 1, 1) * LUMA_WEIGHTS.expand(3, 3)
    if strength['hue'] > 0:
        matrix = hue_rotation((torch.rand(b, generator=generator) * 2 - 1) * strength['hue'] * 2 * math.pi) @ matrix
    # Brightness scales, contrast c maps x to c x + (1 - c) mean; the later steps carry that offset through.
    matrix, scale, shift = (v.to(images) for v in (matrix, brightness * contrast, (1 - contrast) * brightness))
    mean_grey = images.mean((-1, -2)) @ LUMA_WEIGHTS.to(images)
    offset = shift.view(b, 1, 1, 1) * mean_grey[..., None] * matrix.sum(-1).view(b, 1, 1, 3)
    pixels = images.reshape(b, -1, 3, images.shape[-2] * images.shape[-1])
    x = ((scale.view(b, 1, 1) * matrix).unsqueeze(1) @ pixels).view_as(images)
    return (x + offset[..., None, None]).clamp_(0, 1)


def lpe_pose_jitter(lpe: Tensor, shift_px: float, yaw_deg: float, generator: torch.Generator | None = None) -> Tensor:
    """Shift and turn each window's LPE images about the robot (the centre) as a pose error of odometry would.

    Recorded LPE images drawn from the true pose never show the pixel or two by which drifting odometry moves
    the map; this draws one error per window (drift changes slowly), each axis uniform in +-shift_px and the
    heading in +-yaw_deg. The whole image moves, the red past path too, which odometry would keep at the
    centre. Nearest sampling keeps the map's cells sharp as the renderer draws them; the border is repeated.
    lpe (B, T, 3, H, W) with H == W."""
    if shift_px <= 0 and yaw_deg <= 0:
        return lpe
    b, t, c, h, w = lpe.shape
    yaw = (torch.rand(b, generator=generator) * 2 - 1) * math.radians(yaw_deg)
    shift = (torch.rand(b, 2, generator=generator) * 2 - 1) * shift_px * 2 / torch.tensor([w, h])
    cos, sin = torch.cos(yaw), torch.sin(yaw)
    theta = torch.stack([torch.stack([cos, -sin, shift[:, 0]], -1), torch.stack([sin, cos, shift[:, 1]], -1)], 1)
    grid = F.affine_grid(theta.to(lpe), [b, c, h, w], align_corners=False).repeat_interleave(t, 0)
    moved = F.grid_sample(lpe.reshape(b * t, c, h, w), grid, mode='nearest', padding_mode='border',
                          align_corners=False)
    return moved.view(b, t, c, h, w)
