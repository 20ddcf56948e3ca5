"""`dataset build` on bags written here with rosbags: sync, label, stride, gaps, summary, errors, atomicity."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import yaml
from conftest import tiny_config

from intentionnet_controller.bags import INTENTION_RULE_KEY, BagError
from intentionnet_controller.dataset import DatasetError, build_dataset, open_dataset
from intentionnet_controller.synthetic import command_at, write_bag


def test_build_syncs_labels_strides_and_splits_at_the_gap(dataset_dir):
    data = open_dataset(dataset_dir)
    manifest = json.loads((dataset_dir / 'dataset.json').read_text())
    # 10 s at 15 Hz minus the 1 s gap at 5 s: two runs of 75 and 60 frames, every third kept
    assert [len(s.intention) for s in data.sequences] == [25, 20]
    assert manifest['summary']['frames'] == 45
    assert manifest['summary']['dropped']['drive']['synchronised_frames'] == 135
    assert abs(manifest['summary']['frame_period_s'] - 0.2) < 1e-6
    seq = data.sequences[0]
    assert seq.images.shape == (25, 3, 32, 32, 3) and seq.images.dtype == np.uint8
    for i in (0, 7, 24):  # frame i of the stride-3 run was recorded at t = 3 i / 15; label = that command
        word, linear, angular = command_at(3 * i / 15.0)
        assert data.intentions[seq.intention[i]] == word
        assert seq.command[i] == pytest.approx([linear, angular], abs=1e-6)
    assert sum(manifest['summary']['intentions'].values()) == 45


def test_sqlite3_bags_are_read_too(tmp_path):
    bag = write_bag(tmp_path / 'sqlite', seconds=3.0, storage='sqlite3')
    summary = build_dataset([bag], tmp_path / 'out', tiny_config(), progress=False)
    assert summary['frames'] == 15 and summary['sequences'] == 1


def test_missing_topic_is_reported_by_file_and_topic_and_nothing_is_written(tmp_path):
    good = write_bag(tmp_path / 'good', seconds=2.0)
    bad = write_bag(tmp_path / 'noleft', seconds=2.0, skip_topics=('/camera/left/image_raw',))
    with pytest.raises(BagError, match=r'noleft: topic "camera/left/image_raw"'):
        build_dataset([good, bad], tmp_path / 'out', tiny_config(), progress=False)
    assert not (tmp_path / 'out').exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith('.')] == []


def test_truncated_bag_is_reported_by_file(tmp_path):
    bag = write_bag(tmp_path / 'cut', seconds=2.0)
    mcap = next(bag.glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    with pytest.raises(BagError, match='cut'):
        build_dataset([bag], tmp_path / 'out', tiny_config(), progress=False)
    assert not (tmp_path / 'out').exists()


def test_existing_output_needs_force(tmp_path, bag):
    (tmp_path / 'out').mkdir()
    with pytest.raises(DatasetError, match='already exists'):
        build_dataset([bag], tmp_path / 'out', tiny_config(), progress=False)
    build_dataset([bag], tmp_path / 'out', tiny_config(), force=True, progress=False)
    assert open_dataset(tmp_path / 'out').sequences


def test_open_dataset_names_the_missing_manifest(tmp_path):
    with pytest.raises(DatasetError, match=r'dataset\.json'):
        open_dataset(tmp_path)


def recorded_under(bag, target, rule):
    """A copy of the bag whose metadata.yaml names the DLM rule, as `generate` records it."""
    copy = shutil.copytree(bag, target)
    info = yaml.safe_load((copy / 'metadata.yaml').read_text())
    info['rosbag2_bagfile_information']['custom_data'] = {INTENTION_RULE_KEY: json.dumps(rule)}
    (copy / 'metadata.yaml').write_text(yaml.safe_dump(info))
    return copy


def test_the_bags_intention_rule_is_kept_and_two_rules_are_refused(bag, tmp_path):
    five, seventeen = {'max_influence_radius_m': 5.0}, {'max_influence_radius_m': 17.0}
    first, second = recorded_under(bag, tmp_path / 'a', five), recorded_under(bag, tmp_path / 'b', five)
    build_dataset([first, second], tmp_path / 'same', tiny_config(), progress=False)
    assert open_dataset(tmp_path / 'same').manifest['intention_rule'] == five
    build_dataset([first, bag], tmp_path / 'unsaid', tiny_config(), progress=False)   # a plain bag does not say
    assert open_dataset(tmp_path / 'unsaid').manifest['intention_rule'] is None
    other = recorded_under(bag, tmp_path / 'c', seventeen)
    with pytest.raises(DatasetError, match=r'different intention rules \(max_influence_radius_m: 5.0 vs 17.0\)'):
        build_dataset([first, other], tmp_path / 'mixed', tiny_config(), progress=False)
    assert not (tmp_path / 'mixed').exists()
    (other / 'metadata.yaml').write_text((other / 'metadata.yaml').read_text().replace('17.0', '17.0 ]'))
    with pytest.raises(BagError, match='is not a JSON mapping'):
        build_dataset([other], tmp_path / 'broken', tiny_config(), progress=False)
