"""`intentionnet export`: TorchScript and ONNX steps reproduce the eager network, and a bad export is refused."""

from __future__ import annotations

import argparse
import json

import numpy as np
import onnxruntime
import pytest
import torch
from conftest import save_tiny_checkpoint

from intentionnet_controller import export
from intentionnet_controller.checkpoint import model_from_checkpoint
from intentionnet_controller.commands import run_export


def two_eager_steps(checkpoint, images, intention):
    """The eager network's second output and state from zero memories (what a robot's second frame gives)."""
    model, _cfg, _ = model_from_checkpoint(checkpoint)
    model.eval()
    with torch.no_grad():
        _, state = model.step(images, intention, None, None)
        return model.step(images, intention, state, None)


def exported(checkpoint, out, fmt):
    assert run_export(argparse.Namespace(checkpoint=str(checkpoint), out=str(out), format=fmt, json=True)) == 0
    return json.loads((out / 'export.json').read_text())


def test_torchscript_export_matches_the_eager_model(checkpoint, tmp_path):
    manifest = exported(checkpoint, tmp_path / 'ts', 'torchscript')
    assert manifest['format'] == 'torchscript'
    assert sorted(manifest['files']) == ['forward.ts', 'left.ts', 'right.ts', 'stop.ts']
    left = torch.jit.load(str(tmp_path / 'ts' / 'left.ts'))
    images = torch.randn(1, 3, 3, 32, 32)
    traced = left(images, *[torch.zeros(shape) for shape in manifest['memory_shapes']])
    traced = left(images, *traced[1:])
    out, state = two_eager_steps(checkpoint, images, torch.tensor([1]))
    torch.testing.assert_close(traced[0], out)
    assert len(traced) - 1 == len(export.flatten_state(state))


def test_onnx_export_runs_in_onnxruntime_as_the_eager_model(checkpoint, tmp_path):
    manifest = exported(checkpoint, tmp_path / 'onnx', 'onnx')
    assert manifest['format'] == 'onnx' and manifest['max_abs_error'] <= export.ONNX_TOLERANCE
    session = onnxruntime.InferenceSession(str(tmp_path / 'onnx' / 'right.onnx'), providers=['CPUExecutionProvider'])
    assert [i.name for i in session.get_inputs()] == manifest['inputs']
    images = torch.randn(1, 3, 3, 32, 32)
    memories = [np.zeros(shape, np.float32) for shape in manifest['memory_shapes']]
    for _ in range(2):
        out, *memories = session.run(None, dict(zip(manifest['inputs'], [images.numpy(), *memories], strict=True)))
    eager, _ = two_eager_steps(checkpoint, images, torch.tensor([manifest['files'].index('right.onnx')]))
    np.testing.assert_allclose(out, eager.numpy(), atol=1e-5)


def test_onnx_export_of_an_lpe_network_takes_the_lpe_image(tmp_path):
    path = save_tiny_checkpoint(tmp_path / 'lpe.pt', 'intentionnet_lpe')
    manifest = exported(path, tmp_path / 'onnx', 'onnx')
    assert manifest['files'] == ['lpe.onnx'] and manifest['inputs'] == ['images', 'lpe']
    assert manifest['memory_shapes'] == []


def test_an_export_that_differs_from_the_eager_model_is_refused_and_leaves_nothing(checkpoint, tmp_path, monkeypatch,
                                                                                   capsys):
    monkeypatch.setattr(export, 'ONNX_TOLERANCE', -1.0)   # no export can be that exact
    args = argparse.Namespace(checkpoint=str(checkpoint), out=str(tmp_path / 'onnx'), format='onnx', json=False)
    assert run_export(args) == 1
    assert 'onnxruntime differs from the eager model' in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_an_unknown_format_is_named():
    with pytest.raises(ValueError, match='one of torchscript, onnx'):
        export.export_model('unused.pt', 'unused', 'tensorrt')
