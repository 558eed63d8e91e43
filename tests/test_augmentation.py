"""The symmetric views (``algo=symmetric``) without a trained run: the maps of the area, and the
choice over the views of a scoring rule whose logits a test can compute by hand."""

from __future__ import annotations

import pytest
import torch

from ris_torchrl import RISUAVEnv, SystemConfig
from ris_torchrl.augmentation import SymmetricPolicy, symmetries
from ris_torchrl.policies import GreedyCandidates


def test_the_maps_of_the_area_keep_distances_and_the_area():
    """Eight distinct maps of a square (four of a rectangle), the identity first, each keeping
    every pairwise distance and every point inside the area; heights pass through."""
    points = torch.rand(50, 2) * torch.tensor([400.0, 300.0])
    for x_max, y_max, count in ((400.0, 400.0, 8), (400.0, 300.0, 4)):
        maps = symmetries(x_max, y_max)
        assert len(maps) == count and torch.equal(maps[0](points), points)
        images = torch.stack([g(points) for g in maps])
        pairwise = (images[..., :, None, :] - images[..., None, :, :]).norm(dim=-1)
        assert torch.allclose(pairwise, pairwise[0].expand_as(pairwise), atol=1e-3)
        assert ((images >= 0) & (images <= torch.tensor([x_max, y_max]))).all()
        assert len({tuple(g(torch.tensor([10.0, 30.0])).tolist()) for g in maps}) == count
    lifted = torch.tensor([[10.0, 30.0, 20.0]])
    assert all(g(lifted)[0, 2].item() == 20.0 for g in symmetries(400.0, 400.0))


def distance_scores(bonus_view: int, batch_dims: int):
    """``env -> policy``: Greedy's candidates scored by minus the distance from the UAV to each
    candidate's device; in view ``bonus_view`` of the eight (a batch of ``batch_dims`` + 1 axes),
    the farthest candidate lifted just above that view's best."""

    def on(view_env):
        candidates = GreedyCandidates(view_env)

        def act(td):
            chosen, params = candidates(td)
            devices = view_env.device_positions.expand(*td.batch_size, -1, -1)
            devices = devices.gather(-2, chosen[..., None].expand(*chosen.shape, 2))
            logits = -(devices - td["uav_position"][..., None, :]).norm(dim=-1)
            if td.batch_dims == batch_dims + 1:  # the eight views
                view = logits[bonus_view]
                farthest = view.argmin(-1, keepdim=True)
                view.scatter_add_(-1, farthest, view.amax(-1, keepdim=True) - view.gather(-1, farthest) + 1.0)
            td["candidates", "discrete"], td["candidates", "params"], td["logits"] = chosen, params, logits
            return td

        return act

    return on


@pytest.mark.parametrize("bonus_view", [0, 5])
def test_the_views_take_the_candidate_of_the_best_mean_log_probability_in_the_envs_frame(bonus_view):
    """Logits of distances only are the same in every view; a bonus of gap + 1 in one view (the
    identity's or another's) moves the mean log-probability less than the distances do, so the
    choice is the best of one view alone, written as the env's own candidate (absolute moves), at
    every slot (the views kept between calls), with two RISs and a batch of two axes whose envs
    start apart."""
    system = SystemConfig(
        n_slots=5,
        n_devices=6,
        move_frame="absolute",
        random_start=True,
        ris_positions=[[100.0, 100.0, 20.0], [300.0, 250.0, 20.0]],
    )
    env = RISUAVEnv(system, batch_size=(2, 3), seed=0)
    state = env.reset()
    policy = SymmetricPolicy(env, distance_scores(bonus_view, env.batch_dims))
    for _ in range(2):
        alone = distance_scores(bonus_view, env.batch_dims)(env)(state.clone())
        logits = alone["logits"]
        assert ((logits.amax(-1) - logits.amin(-1)) > 1.0).all()
        chosen = policy(state.clone())
        best = logits.argmax(-1, keepdim=True)
        assert torch.equal(chosen["action", "discrete"], alone["candidates", "discrete"].gather(-1, best)[..., 0])
        params = alone["candidates", "params"]
        expected = params.gather(-2, best[..., None].expand(*best.shape, params.shape[-1]))[..., 0, :]
        assert torch.equal(chosen["action", "params"], expected)
        state = env.step(chosen)["next"]


def fixed_scores(preferred: dict[int, float]):
    """``env -> policy``: Greedy's candidates with logit ``preferred[k]`` on candidate k (0 on the
    others), the same in every view."""

    def on(view_env):
        candidates = GreedyCandidates(view_env)

        def act(td):
            chosen, params = candidates(td)
            logits = torch.zeros(chosen.shape)
            for k, logit in preferred.items():
                logits[..., k] = logit
            td["candidates", "discrete"], td["candidates", "params"], td["logits"] = chosen, params, logits
            return td

        return act

    return on


def test_an_ensemble_takes_the_candidate_of_the_best_log_probability_averaged_over_its_runs():
    """Two runs that prefer the candidates of devices 2 and 3 by 2 and both device 4's by 1.5:
    each alone takes its own, the two together device 4's (mean logits 1, 1, 1.5), written as the
    env's own candidate."""
    env = RISUAVEnv(SystemConfig(n_slots=5, n_devices=6, move_frame="absolute"), batch_size=(3,), seed=0)
    state = env.reset()
    first, second = fixed_scores({3: 2.0, 5: 1.5}), fixed_scores({4: 2.0, 5: 1.5})
    own = fixed_scores({})(env)(state.clone())
    assert own["candidates", "discrete"][:, 3:6].tolist() == [[2, 3, 4]] * 3  # candidate 1 + n: device n's
    for members, expected in (([first], 3), ([second], 4), ([first, second], 5)):
        chosen = SymmetricPolicy(env, members)(state.clone())
        assert torch.equal(chosen["action", "discrete"], own["candidates", "discrete"][..., expected])
        assert torch.equal(chosen["action", "params"], own["candidates", "params"][..., expected, :])


def test_a_heuristic_is_refused_as_the_base():
    env = RISUAVEnv(SystemConfig(n_slots=5, n_devices=6), batch_size=(2,), seed=0)
    with pytest.raises(ValueError, match="base='greedy' is invalid: allowed a trained run's directory"):
        SymmetricPolicy(env, "greedy")
    with pytest.raises(ValueError, match="base='whittle' is invalid: allowed a trained run's directory"):
        SymmetricPolicy(env, [fixed_scores({}), "whittle"])
