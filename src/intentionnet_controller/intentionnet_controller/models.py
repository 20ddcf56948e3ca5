"""DECISION (per-intention ConvLSTM memories at three scales) and the feed-forward IntentionNet controllers."""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor, nn

# A recurrent state: per block, per intention, (h, c) of shape (N, C, S, S), N = batch x cameras.
State = list[list[tuple[Tensor, Tensor]]]
# Dropout masks sampled once per sequence: per block (x, h, g), each (N, C, 1, 1), or None at run time.
Masks = list[tuple[Tensor, Tensor, Tensor]] | None


def group_count(channels: int, most: int = 32) -> int:
    """The largest number of GroupNorm groups up to `most` that divides `channels`."""
    return next(g for g in range(min(most, channels), 0, -1) if channels % g == 0)


def conv_norm_relu(in_channels: int, out_channels: int, kernel: int, stride: int) -> nn.Sequential:
    """A convolution followed by GroupNorm and ReLU, the building brick of every CNN here."""
    return nn.Sequential(
        nn.Conv2d(in_channels, out_channels, kernel, stride, kernel // 2, bias=False),
        nn.GroupNorm(group_count(out_channels), out_channels),
        nn.ReLU(inplace=True),
    )


def cnn(in_channels: int, widths: list[int], kernel: int = 3) -> nn.Sequential:
    """A stack of stride-2 conv-GN-ReLU layers, one per width."""
    layers, channels = [], in_channels
    for width in widths:
        layers.append(conv_norm_relu(channels, width, kernel, 2))
        channels = width
    return nn.Sequential(*layers)


class PeepholeConvLSTMCell(nn.Module):
    """The modified peephole ConvLSTM of appendix A: convolutional peepholes, GroupNorm on every gate."""

    def __init__(self, in_channels: int, hidden: int, kernel: int):
        super().__init__()
        pad = kernel // 2
        self.hidden = hidden
        self.input_conv = nn.Conv2d(in_channels + hidden, 4 * hidden, kernel, padding=pad)   # W_x*, W_h*, b
        self.peephole_prev = nn.Conv2d(hidden, 2 * hidden, kernel, padding=pad, bias=False)  # W_ci, W_cf
        self.peephole_new = nn.Conv2d(hidden, hidden, kernel, padding=pad, bias=False)       # W_co
        groups = group_count(hidden)
        self.norm_ifg = nn.GroupNorm(3 * groups, 3 * hidden)  # contiguous groups: one GN per gate
        self.norm_o = nn.GroupNorm(groups, hidden)

    def forward(self, x: Tensor, h: Tensor, c: Tensor) -> tuple[Tensor, Tensor]:
        """One step; x and h arrive already dropped out, g is dropped out by the caller's hook."""
        z = self.input_conv(torch.cat([x, h], 1))
        z_ifg, z_o = z[:, :3 * self.hidden], z[:, 3 * self.hidden:]
        peep = self.peephole_prev(c)
        z_ifg = z_ifg + torch.cat([peep, torch.zeros_like(peep[:, :self.hidden])], 1)
        i, f, g = self.norm_ifg(z_ifg).chunk(3, 1)
        return torch.sigmoid(i), torch.sigmoid(f), torch.tanh(g), z_o

    def finish(self, i: Tensor, f: Tensor, g: Tensor, z_o: Tensor, c: Tensor) -> tuple[Tensor, Tensor]:
        """c_t = f c + i g, then the output gate peeks at c_t: h_t = o tanh(c_t)."""
        c_new = f * c + i * g
        o = torch.sigmoid(self.norm_o(z_o + self.peephole_new(c_new)))
        return o * torch.tanh(c_new), c_new


def channel_mask(n: int, channels: int, p: float, like: Tensor) -> Tensor:
    """A channel-wise (2D) dropout mask, scaled so the expectation is unchanged."""
    keep = torch.rand(n, channels, 1, 1, device=like.device, dtype=like.dtype) >= p
    return keep.to(like.dtype) / (1.0 - p)


def rows_of(intention: Tensor, k: int) -> Tensor:
    """Indices of the rows whose intention is k."""
    return (intention == k).nonzero(as_tuple=True)[0]


class MemoryBlock(nn.Module):
    """One DECISION block: a ConvLSTM memory per intention (the intention picks one), then a strided conv."""

    def __init__(self, in_channels: int, hidden: int, n_intentions: int, kernel: int):
        super().__init__()
        self.hidden = hidden
        self.cells = nn.ModuleList(PeepholeConvLSTMCell(in_channels, hidden, kernel) for _ in range(n_intentions))
        self.down = conv_norm_relu(hidden, hidden, kernel, 2)

    def initial(self, x: Tensor) -> list[tuple[Tensor, Tensor]]:
        """Zero memories for every intention, shaped like x's rows and spatial size."""
        zeros = x.new_zeros(x.shape[0], self.hidden, x.shape[2], x.shape[3])
        return [(zeros, zeros) for _ in self.cells]

    def forward(self, x: Tensor, intention: Tensor, memory: list[tuple[Tensor, Tensor]],
                masks: tuple[Tensor, Tensor, Tensor] | None) -> tuple[Tensor, list[tuple[Tensor, Tensor]]]:
        """Route each row through its intention's memory; the other memories stay as they were."""
        fused = x.new_empty(x.shape[0], self.hidden, x.shape[2], x.shape[3])
        new_memory = list(memory)
        for k, cell in enumerate(self.cells):
            rows = rows_of(intention, k)
            if rows.numel() == 0:
                continue
            everyone = rows.numel() == x.shape[0]
            h, c = memory[k] if everyone else (memory[k][0][rows], memory[k][1][rows])
            xk = x if everyone else x[rows]
            if masks is not None:
                mx, mh, mg = (m if everyone else m[rows] for m in masks)
                xk, h = xk * mx, h * mh
            i, f, g, z_o = cell(xk, h, c)
            if masks is not None:
                g = g * mg
            h_new, c_new = cell.finish(i, f, g, z_o, c)
            if everyone:
                fused, new_memory[k] = h_new, (h_new, c_new)
            else:
                fused = fused.index_put((rows,), h_new)
                new_memory[k] = (memory[k][0].index_put((rows,), h_new), memory[k][1].index_put((rows,), c_new))
        return self.down(fused), new_memory


class IntentionHeads(nn.Module):
    """One MLP per intention (the DLM switch): only the selected head computes and learns."""

    def __init__(self, features: int, hidden: int, n_intentions: int, dropout: float):
        super().__init__()
        self.heads = nn.ModuleList(
            nn.Sequential(nn.Linear(features, hidden), nn.ReLU(inplace=True), nn.Dropout(dropout),
                          nn.Linear(hidden, 2), nn.Tanh())
            for _ in range(n_intentions))

    def forward(self, features: Tensor, intention: Tensor) -> Tensor:
        """Normalised (linear, angular) in [-1, 1] per row, from the row's intention head."""
        out = features.new_zeros(features.shape[0], 2)
        for k, head in enumerate(self.heads):
            rows = rows_of(intention, k)
            if rows.numel() == features.shape[0]:
                return head(features)
            if rows.numel():
                out = out.index_put((rows,), head(features[rows]))
        return out


def head_features(model_config: dict[str, Any], channels: int, cameras: int) -> int:
    """Flattened feature length after pooling every camera's map to head_pool x head_pool."""
    return channels * model_config['head_pool'] ** 2 * cameras


class Decision(nn.Module):
    """DECISION: shared stem per camera, memory blocks routed by the DLM intention, per-intention heads."""

    recurrent = True
    intention_kind = 'dlm'

    def __init__(self, cfg: dict[str, Any]):
        super().__init__()
        n_int, kernel = len(cfg['intentions']), cfg['kernel_size']
        self.cameras, self.dropout = len(cfg['cameras']), cfg['dropout']
        self.stem = cnn(3, cfg['stem_widths'], kernel)
        blocks, channels = [], cfg['stem_widths'][-1]
        for width in cfg['block_widths']:
            blocks.append(MemoryBlock(channels, width, n_int, kernel))
            channels = width
        self.blocks = nn.ModuleList(blocks)
        self.pool = nn.AdaptiveAvgPool2d(cfg['head_pool'])
        self.heads = IntentionHeads(head_features(cfg, channels, self.cameras), cfg['head_hidden'], n_int,
                                    cfg['dropout'])

    def sample_masks(self, batch: int, like: Tensor) -> Masks:
        """Per-sequence channel-wise masks on x, h (MC dropout) and g (recurrent dropout) of every block."""
        if not self.training or self.dropout == 0.0:
            return None
        n, masks, channels = batch * self.cameras, [], self.stem[-1][0].out_channels
        for block in self.blocks:
            masks.append((channel_mask(n, channels, self.dropout, like),
                          channel_mask(n, block.hidden, self.dropout, like),
                          channel_mask(n, block.hidden, self.dropout, like)))
            channels = block.hidden
        return masks

    def step(self, images: Tensor, intention: Tensor, state: State | None, masks: Masks) -> tuple[Tensor, State]:
        """One time step: images (B, cameras, 3, H, W) normalised, intention (B,) long -> (B, 2), state."""
        b = images.shape[0]
        x = self.stem(images.flatten(0, 1))
        rows_intention = intention.repeat_interleave(self.cameras)
        new_state = []
        for j, block in enumerate(self.blocks):
            memory = state[j] if state is not None else block.initial(x)
            x, memory = block(x, rows_intention, memory, masks[j] if masks is not None else None)
            new_state.append(memory)
        features = self.pool(x).reshape(b, -1)
        return self.heads(features, intention), new_state

    def forward(self, images: Tensor, intention: Tensor, state: State | None = None, masks: Masks = None,
                loss_from: int = 0, snapshot_at: int | None = None) -> tuple[Tensor, State | None]:
        """Run T steps of (B, T, cameras, 3, H, W); return outputs from step loss_from on and the detached
        state after snapshot_at steps (for TBPTT's next window), or after all steps when it is None."""
        steps = images.shape[1]
        snapshot_at = steps if snapshot_at is None else snapshot_at
        snapshot = detach_state(state) if snapshot_at == 0 else None
        outputs = []
        for t in range(steps):
            out, state = self.step(images[:, t], intention[:, t], state, masks)
            if t >= loss_from:
                outputs.append(out)
            if t + 1 == snapshot_at:
                snapshot = detach_state(state)
        return torch.stack(outputs, 1), snapshot


def detach_state(state: State | None) -> State | None:
    """The same memories cut from the graph (the truncation of TBPTT)."""
    if state is None:
        return None
    return [[(h.detach(), c.detach()) for h, c in block] for block in state]


class FeedForward(nn.Module):
    """Shared logic of the memory-less IntentionNet controllers: T steps folded into the batch."""

    recurrent = False

    def __init__(self, cfg: dict[str, Any]):
        super().__init__()
        self.cameras = len(cfg['cameras'])
        widths = list(cfg['stem_widths']) + list(cfg['block_widths'])
        self.backbone = nn.Sequential(cnn(3, widths, cfg['kernel_size']), nn.AdaptiveAvgPool2d(cfg['head_pool']))
        self.camera_features = head_features(cfg, widths[-1], self.cameras)

    def sample_masks(self, batch: int, like: Tensor) -> Masks:
        """Feed-forward controllers use ordinary dropout in their heads only."""
        return None

    def encode(self, images: Tensor) -> Tensor:
        """(N, cameras, 3, H, W) -> (N, features)."""
        return self.backbone(images.flatten(0, 1)).reshape(images.shape[0], -1)

    def forward(self, images: Tensor, intention: Tensor, state: None = None, masks: Masks = None,
                loss_from: int = 0, snapshot_at: int | None = None) -> tuple[Tensor, None]:
        """Same signature as Decision.forward; there is no state to carry."""
        images, intention = images[:, loss_from:], intention[:, loss_from:]
        b, t = images.shape[:2]
        out = self.step(images.flatten(0, 1), intention.flatten(0, 1), None, None)[0]
        return out.reshape(b, t, 2), None


class IntentionNetDLM(FeedForward):
    """IntentionNet steered by DLM: camera CNN features into a switch of per-intention MLPs."""

    intention_kind = 'dlm'

    def __init__(self, cfg: dict[str, Any]):
        super().__init__(cfg)
        self.heads = IntentionHeads(self.camera_features, cfg['head_hidden'], len(cfg['intentions']), cfg['dropout'])

    def step(self, images: Tensor, intention: Tensor, state: None, masks: Masks) -> tuple[Tensor, None]:
        """(B, cameras, 3, H, W), intention (B,) long -> (B, 2)."""
        return self.heads(self.encode(images), intention), None


class IntentionNetLPE(FeedForward):
    """IntentionNet steered by LPE: a CNN on the LPE image, its features concatenated with the cameras'."""

    intention_kind = 'lpe'

    def __init__(self, cfg: dict[str, Any]):
        super().__init__(cfg)
        self.lpe = nn.Sequential(cnn(3, cfg['lpe_widths'], cfg['kernel_size']), nn.AdaptiveAvgPool2d(cfg['head_pool']))
        features = self.camera_features + cfg['lpe_widths'][-1] * cfg['head_pool'] ** 2
        self.head = nn.Sequential(nn.Linear(features, cfg['head_hidden']), nn.ReLU(inplace=True),
                                  nn.Dropout(cfg['dropout']), nn.Linear(cfg['head_hidden'], 2), nn.Tanh())

    def step(self, images: Tensor, intention: Tensor, state: None, masks: Masks) -> tuple[Tensor, None]:
        """(B, cameras, 3, H, W), intention = LPE image (B, 3, H, W) normalised -> (B, 2)."""
        lpe = self.lpe(intention).flatten(1)
        return self.head(torch.cat([self.encode(images), lpe], 1)), None


def build_model(model_config: dict[str, Any]) -> nn.Module:
    """The network named by model.architecture."""
    kinds = {'decision': Decision, 'intentionnet_dlm': IntentionNetDLM, 'intentionnet_lpe': IntentionNetLPE}
    return kinds[model_config['architecture']](model_config)


def count_flops(model: nn.Module, model_config: dict[str, Any]) -> float:
    """Multiply-adds x 2 of one run-time step (conv and linear layers that actually run), by forward hooks."""
    total = [0.0]

    def conv_hook(module: nn.Conv2d, _inputs, output: Tensor) -> None:
        kh, kw = module.kernel_size
        total[0] += 2.0 * output.numel() * (module.in_channels // module.groups) * kh * kw

    def linear_hook(module: nn.Linear, _inputs, output: Tensor) -> None:
        total[0] += 2.0 * output.numel() * module.in_features

    hooks = [m.register_forward_hook(conv_hook) for m in model.modules() if isinstance(m, nn.Conv2d)]
    hooks += [m.register_forward_hook(linear_hook) for m in model.modules() if isinstance(m, nn.Linear)]
    size, cams = model_config['image_size'], len(model_config['cameras'])
    images = torch.zeros(1, cams, 3, size, size)
    intention = torch.zeros(1, 3, size, size) if model.intention_kind == 'lpe' else torch.zeros(1, dtype=torch.long)
    was_training = model.training
    model.eval()
    with torch.inference_mode():
        model.step(images, intention, None, None)
    model.train(was_training)
    for hook in hooks:
        hook.remove()
    return total[0]
