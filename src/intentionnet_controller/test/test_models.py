"""Shapes of every architecture and DECISION's intention routing (memories and heads)."""

from __future__ import annotations

import pytest
import torch
from conftest import tiny_config

from intentionnet_controller.config import load_config
from intentionnet_controller.models import build_model, count_flops, group_count


def inputs(cfg: dict, batch: int, steps: int, intention: int = 0):
    size = cfg['image_size']
    images = torch.randn(batch, steps, 3, 3, size, size)
    if cfg['architecture'] == 'intentionnet_lpe':
        return images, torch.randn(batch, steps, 3, size, size)
    return images, torch.full((batch, steps), intention, dtype=torch.long)


@pytest.mark.parametrize('architecture', ['decision', 'intentionnet_dlm', 'intentionnet_lpe'])
def test_shapes_and_range(architecture):
    cfg = load_config(tiny_config(architecture))['model']
    model = build_model(cfg).eval()
    out, _ = model(*inputs(cfg, batch=2, steps=4), loss_from=1)
    assert out.shape == (2, 3, 2)
    assert out.abs().max() <= 1.0
    assert count_flops(model, cfg) > 0


def test_group_count_divides_and_caps_at_32():
    assert group_count(48) == 24 and group_count(64) == 32 and group_count(8) == 8 and group_count(7) == 7


def test_only_the_selected_memory_changes_and_learns():
    torch.manual_seed(0)
    cfg = load_config(tiny_config())['model']
    model = build_model(cfg).train()
    left, forward = cfg['intentions'].index('left'), cfg['intentions'].index('forward')
    images, _ = inputs(cfg, batch=1, steps=1)
    _, state = model(images, torch.full((1, 1), forward))
    before = [[(h.clone(), c.clone()) for h, c in block] for block in state]
    out, after = model.step(images[:, 0], torch.tensor([left]), state, model.sample_masks(1, images))
    out.sum().backward()
    for block_before, block_after in zip(before, after, strict=True):
        for k, ((h0, c0), (h1, c1)) in enumerate(zip(block_before, block_after, strict=True)):
            changed = not torch.equal(h0, h1) or not torch.equal(c0, c1)
            assert changed == (k == left), f'memory {cfg["intentions"][k]} changed={changed}'
    for k in range(len(cfg['intentions'])):
        cell_grads = [p.grad for block in model.blocks for p in block.cells[k].parameters()]
        head_grads = [p.grad for p in model.heads.heads[k].parameters()]
        has_grad = any(g is not None and g.abs().sum() > 0 for g in cell_grads + head_grads)
        assert has_grad == (k == left), f'intention {cfg["intentions"][k]} received gradient={has_grad}'


def test_mixed_batch_routes_each_row_to_its_head():
    torch.manual_seed(0)
    cfg = load_config(tiny_config())['model']
    model = build_model(cfg).eval()
    images, _ = inputs(cfg, batch=2, steps=1)
    mixed, _ = model(images, torch.tensor([[0], [2]]))
    alone0, _ = model(images[:1], torch.tensor([[0]]))
    alone1, _ = model(images[1:], torch.tensor([[2]]))
    torch.testing.assert_close(mixed, torch.cat([alone0, alone1]), rtol=1e-4, atol=1e-5)
