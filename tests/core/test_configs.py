"""Every config file composes; the cheap plugins instantiate; the Table II preset and variants resolve."""

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate

CONF = Path(__file__).resolve().parents[2] / "conf"
GROUPS = ("task", "objects", "sensor", "perception", "map", "controller", "arm", "experiment")
CHEAP = ("sensor", "map", "controller", "experiment")  # no simulator, no weights, no files


def _options(group):
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def _compose(overrides=(), hydra_config=False):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=hydra_config)


@pytest.mark.parametrize(("group", "option"), [(g, o) for g in GROUPS for o in _options(g)])
def test_every_group_option_composes_and_names_a_real_class(group, option):
    overrides = [f"{group}={option}"]
    if group == "objects" and option == "mesh_dir":
        overrides += ["objects.adversarial_dir=/tmp", "objects.household_dir=/tmp"]
    cfg = _compose(overrides)
    target = cfg[group]._target_
    assert callable(_resolve(target))
    if group in CHEAP:
        kwargs = {"fov_rad": 1.0} if cfg[group].get("fov_rad", "absent") is None else {}
        assert instantiate(cfg[group], **kwargs) is not None


def _resolve(dotted):
    import importlib

    module, name = dotted.rsplit(".", 1)
    return getattr(importlib.import_module(module), name)


@pytest.mark.parametrize("variant", _options("variant"))
def test_every_table2_variant_sets_its_controller(variant):
    cfg = _compose([f"variant={variant}"])
    target = cfg.controller._target_.rsplit(".", 1)[-1]
    if variant.startswith("oracle_"):
        assert cfg.perception._target_.endswith("OracleGraspPredictor")
        variant = variant[len("oracle_"):]
    assert cfg.experiment.recovery == ("push" if variant.endswith("_push") else "none")
    variant = variant.removesuffix("_push")
    if variant.startswith("mvp_g"):
        assert target == "MVPPolicy"
        assert cfg.controller.gamma == pytest.approx(int(variant[5:]) / 100)
    else:
        expected = {"single_view": "SingleViewPolicy", "single_view_map": "SingleViewPolicy",
                    "no_exploration": "NoExplorationPolicy", "fixed_25": "FixedSpiralPolicy",
                    "fixed_50": "FixedSpiralPolicy"}[variant]
        assert target == expected
        if variant.startswith("fixed"):
            assert cfg.controller.n_views == int(variant[-2:])


def test_single_view_is_the_detectors_best_pixel_from_the_centre_and_its_map_ablation_is_not():
    paper = _compose(["variant=single_view"])
    assert paper.map._target_.endswith("SingleFrameGrasps") and paper.arm.start_jitter_m == 0.0
    assert _compose(["controller=single_view"]).map._target_.endswith("SingleFrameGrasps")
    ablation = _compose(["variant=single_view_map"])
    assert ablation.map._target_.endswith("GridMap")
    assert ablation.arm.start_jitter_m == _compose().arm.start_jitter_m > 0


def test_table2_preset_sweeps_every_row_in_parallel():
    cfg = _compose(["experiment=table2"], hydra_config=True)
    assert cfg.hydra.mode.name == "MULTIRUN"
    rows = cfg.hydra.sweeper.params.variant.split(",")
    ablations = ("single_view_map", "oracle_single_view_map", "oracle_mvp_g020", "mvp_g020_push", "single_view_push")
    assert sorted(rows) == [v for v in _options("variant") if v not in ablations]  # the paper's 13 rows
    assert cfg.experiment.piles >= 2
    assert "joblib" in cfg.hydra.launcher._target_.lower()


def test_defaults_are_the_documented_ones():
    cfg = _compose()
    assert cfg.controller._target_.endswith("MVPPolicy") and cfg.controller.gamma == 0.2
    assert cfg.sensor._target_.endswith("D435Depth")
    assert cfg.task.num_objects == 20


def test_ray_cluster_launcher_config():
    cfg = _compose(["hydra/launcher=ray_cluster"], hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_ == "hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher"
    assert launcher.ray.init.address == "auto" and launcher.ray.remote.num_cpus >= 1
    pytest.importorskip("hydra_plugins.hydra_ray_launcher.ray_launcher", reason="pip install -e .[ray]")
    assert instantiate(launcher) is not None


def test_experiment_defaults_follow_the_authors_code_and_bad_values_are_named():
    from mvp_tasks.experiment.settings import ExperimentSettings

    cfg = _compose()
    assert (cfg.experiment.grasp_depth_m, cfg.experiment.min_quality, cfg.experiment.align_wrist) == (0.01, 0.0, True)
    assert cfg.arm.start_jitter == "normal"
    assert cfg.arm.grasp_width_margin_m == 0.01  # a departure: the authors open to the width (README)
    assert (cfg.map.edge_cells, cfg.map.failure_sigma_m, cfg.map.failure_decay, cfg.map.failure_gain) == (1, 0.0075, 0.5, 0.5)
    assert cfg.experiment.min_grip_depth_m == 0.015  # the fingertips, ~1 cm below the TCP: a 0.5 cm raise at most
    with pytest.raises(ValueError, match=r"experiment.min_grip_depth_m must be a number in \[0, 0.1\] m, got 0.2"):
        ExperimentSettings(min_grip_depth_m=0.2)
    with pytest.raises(ValueError, match="experiment.align_wrist must be true or false, got 'yes'"):
        ExperimentSettings(align_wrist="yes")


@pytest.mark.parametrize("override, message", [
    ("task.num_objects=0", r"task.num_objects must be an integer >= 1 for an experiment .*got 0"),
    ("experiment.piles=abc", r"experiment: experiment.piles must be an integer >= 1, got 'abc'"),
    ("experiment.max_attempts=x", r"experiment.max_attempts must be an integer >= 1 or null, got 'x'"),
    ("objects.library_size=0", r"objects: objects.library_size must be an integer >= 1, got 0"),
    ("objects.library_seed=abc", r"objects: objects.library_seed must be an integer >= 0, got 'abc'"),
])
def test_bad_experiment_values_are_refused_before_the_simulator_starts(override, message):
    from mvp_tasks.experiment.app import ConfigError, build

    with pytest.raises(ConfigError, match=message):
        build(_compose([override]))


def test_heights_and_speed_have_one_source_the_arm():
    def shared(cfg):
        c = cfg.controller
        return (c.z_max_m, c.z_min_m, c.get("speed_mps", cfg.arm.speed_mps), c.get("control_period_s", cfg.arm.control_period_s))

    for controller in ("mvp", "single_view", "no_exploration", "fixed_25", "fixed_50"):
        cfg = _compose([f"controller={controller}"])
        assert shared(cfg) == (cfg.arm.z_max_m, cfg.arm.z_min_m, cfg.arm.speed_mps, cfg.arm.control_period_s) \
            == (0.5, 0.2, 0.1, 0.1)
        moved = _compose([f"controller={controller}", "arm.z_max_m=0.45", "arm.z_min_m=0.25", "arm.speed_mps=0.2",
                          "arm.control_period_s=0.05"])
        assert shared(moved) == (0.45, 0.25, 0.2, 0.05)


#: Plugin arguments whose YAML value is null because the app fills them in at run time.
FILLED_AT_RUN_TIME = {("controller", "fov_rad")}


def _targets(node, path):
    """(path, class, its YAML arguments) of every ``_target_`` in a config file's tree."""
    if isinstance(node, dict):
        if "_target_" in node:
            yield path, _resolve(node["_target_"]), {k: v for k, v in node.items() if not k.startswith("_")}
        for key, value in node.items():
            yield from _targets(value, f"{path}.{key}")


@pytest.mark.parametrize("path", sorted(str(p.relative_to(CONF)) for p in CONF.rglob("*.yaml")))
def test_a_yaml_value_and_its_constructor_default_never_disagree(path):
    """A setting has one value: where a plugin's constructor has a default, its YAML says the same
    (or interpolates another setting, or is null because the app fills it in)."""
    import inspect

    import yaml

    tree = yaml.safe_load((CONF / path).read_text()) or {}
    for where, target, arguments in _targets(tree, path):
        parameters = inspect.signature(target).parameters
        for name, value in arguments.items():
            default = parameters[name].default if name in parameters else inspect.Parameter.empty
            if default is inspect.Parameter.empty or isinstance(value, dict) or "${" in str(value):
                continue
            if value is None and (Path(path).parts[0], name) in FILLED_AT_RUN_TIME:
                continue
            value = tuple(value) if isinstance(value, list) and isinstance(default, tuple) else value
            assert value == default, f"{where}.{name}: the YAML says {value!r}, {target.__name__} {default!r}"


def test_the_training_recipe_and_train_config_never_disagree():
    import dataclasses

    import yaml

    from mvp_tasks.perception.train.training import TrainConfig

    recipe = yaml.safe_load((CONF / "train" / "ggcnn.yaml").read_text())
    for field in dataclasses.fields(TrainConfig):
        if field.name in recipe and field.default is not dataclasses.MISSING:
            assert recipe[field.name] == field.default, (
                f"conf/train/ggcnn.yaml {field.name}: {recipe[field.name]!r}, TrainConfig: {field.default!r}")
