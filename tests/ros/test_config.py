"""A node's method parameters are the registry's: its names and its parameter classes' defaults."""

from __future__ import annotations

import dataclasses

from boir.filters.methods import BUILT_IN_METHODS, get_method, node_parameter_defaults
from boir.ros.config import METHOD_PARAMETERS, NodeConfig
from tests.builders import TWO_GOALS


def test_the_node_parameters_of_the_methods_are_the_registrys_with_their_defaults() -> None:
    defaults = node_parameter_defaults()
    # The names docs/ros.md, the launch files and the nodes use.
    assert list(defaults) == [
        "weight_angle",
        "weight_path",
        "path_max_m",
        "switch_probability",
        "activated_belief",
        "threshold_belief",
        "airm_window_s",
        "rbii1_rate_per_m",
        "ecf_heading_gain",
    ]
    fields = {f.name: f.default for f in dataclasses.fields(NodeConfig)}
    assert {name: fields[name] for name in defaults} == defaults
    # Each default is the parameter class's, of the first built-in method with the name.
    config = NodeConfig(goals=TWO_GOALS)
    for node_name, field_name in METHOD_PARAMETERS.items():
        first = next(m for m in BUILT_IN_METHODS if node_name in get_method(m).node_names)
        spec = {s.name: s for s in get_method(first).params_type.spec()}[field_name]
        assert getattr(config, node_name) == spec.default, node_name


def test_a_node_parameter_sets_the_field_in_every_method_that_declares_it() -> None:
    config = NodeConfig(goals=TWO_GOALS, switch_probability=0.1, rbii1_rate_per_m=2.0)
    for name in BUILT_IN_METHODS:
        params = config.method_params(name).to_dict()
        if "switch_probability" in params:
            assert params["switch_probability"] == 0.1, name
    assert config.method_params("RBII-1").to_dict()["rate_per_m"] == 2.0
