"""Train PPO (stable-baselines3) on rcsmflc/RoverSpeed-v0 for a wall budget on one CPU thread,
then hold it against the zero action, RC-SMFLC and the tuned PI on held-out seeds.

    python tools/train_ppo.py --budget-s 900 --out /work/ppo-runs/rover-rolling

Not a dependency of rcsmflc or of its tests: run it from a venv of its own, e.g.

    python -m venv /work/ppo-venv && . /work/ppo-venv/bin/activate
    pip install torch==2.13.0          # the CPU build; plain `torch` pulls a CUDA build
    pip install stable-baselines3 -e '.[gym]'

What is fixed, and why (docs/gym.md, "A learned baseline: PPO"):

* the action is the hybrid law's adaptive term F_RC (the environment's default, the slot
  RC-SMFLC and the PI fill), rescaled from the Box [-u_max, u_max] to [-1, 1]; the PD and
  feedforward act at every physics step as for every other controller;
* the model acts once per ``--control-period-s`` (default 20 ms, ten physics steps: an
  episode of rover-rolling is then about 3,650 decisions, not 36,500), held in between;
* observations and rewards normalised by VecNormalize (running statistics, frozen and saved
  for evaluation); the reward is the environment's, with c = ``--action-cost`` (its default);
* training episodes are the full scenario (every reset draws a new rolling profile), on seeds
  ``--train-seed``, +1, +2, ...; evaluation on seeds 0 .. ``--eval-seeds`` - 1, as
  ``tools/gym_compare.py --seeds N`` runs them, through gym_compare's own episode loop on its
  environment (one physics step per step; tools/ppo_policy.py holds the model's action);
* one environment, ``torch.set_num_threads(1)``; training stops at the first step past the
  budget and says how many environment steps it took.

The model, its normalisation and meta.json go to ``--out`` (outside git).  The tool prints a
markdown table (whole-run IAE and control TV, the sums over the phases of the metrics
``rcsmflc compare`` prints, and the RMS error after 5 s) per held-out seed and their mean.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import gymnasium as gym  # noqa: E402

import rcsmflc.gym as rg  # noqa: E402
from rcsmflc.config import ConfigError  # noqa: E402
from tools import gym_compare  # noqa: E402
from tools.ppo_policy import PPOPolicy, hidden, hide_indices  # noqa: E402


def make_env(args):
    """The training environment: the scenario, the model's control period, c, actions in
    [-1, 1], the ``--hide`` elements of the observation at 0, a Monitor for the returns."""
    from gymnasium.wrappers import RescaleAction, TransformObservation
    from stable_baselines3.common.monitor import Monitor

    env = gym.make(rg.ENV_ID, scenario=args.scenario, overrides=args.set,
                   control_period_s=args.control_period_s, action_cost=args.action_cost)
    idx = hide_indices(args.hide)
    if idx:
        env = TransformObservation(env, lambda o: hidden(o, idx), env.observation_space)
    return Monitor(RescaleAction(env, -1.0, 1.0))


def train(args) -> dict:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)

    class Budget(BaseCallback):
        """Stops the training at the first step past the wall budget; counts the episodes."""

        def __init__(self, budget_s: float) -> None:
            super().__init__(verbose=1)
            self.budget_s, self.episodes, self.returns = budget_s, 0, []

        def _on_training_start(self) -> None:
            self.t0 = time.monotonic()

        def _on_step(self) -> bool:
            for info in self.locals.get("infos", ()):
                if "episode" in info:
                    self.episodes += 1
                    self.returns.append(float(info["episode"]["r"]))
                    if self.verbose:
                        print(f"  episode {self.episodes}: return {self.returns[-1]:.4f} "
                              f"(-IAE - c T sum|dF|), {self.num_timesteps} steps, "
                              f"{time.monotonic() - self.t0:.0f} s", flush=True)
            return time.monotonic() - self.t0 < self.budget_s

    venv = DummyVecEnv([lambda: make_env(args)])
    venv.seed(args.train_seed)  # the first episode's seed; every later reset takes the next
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=args.gamma)
    model = PPO("MlpPolicy", venv, n_steps=args.n_steps, batch_size=256, n_epochs=10,
                learning_rate=3e-4, gamma=args.gamma, gae_lambda=0.95, clip_range=0.2,
                policy_kwargs={"log_std_init": args.log_std_init, "net_arch": [64, 64]},
                seed=args.train_seed, device="cpu", verbose=0)
    cb = Budget(args.budget_s)
    t0 = time.monotonic()
    model.learn(total_timesteps=10**10, callback=cb)
    wall = time.monotonic() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "model.zip")
    venv.save(str(out / "vecnormalize.pkl"))
    every = venv.get_attr("unwrapped")[0].every  # physics steps per environment step
    meta = {"scenario": args.scenario, "overrides": args.set, "control_period_s":
            args.control_period_s, "action_cost": args.action_cost, "budget_s": args.budget_s,
            "train_wall_s": wall, "env_steps": int(model.num_timesteps),
            "physics_steps": int(model.num_timesteps) * every,
            "episodes_finished": cb.episodes,
            "train_seeds": [args.train_seed, args.train_seed + cb.episodes],
            "hidden": args.hide, "gamma": args.gamma, "n_steps": args.n_steps,
            "log_std_init": args.log_std_init,
            "returns_first_last": [cb.returns[:3], cb.returns[-3:]],
            "versions": versions(), "command": " ".join(sys.argv)}
    (out / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"trained {meta['env_steps']} environment steps ({cb.episodes} whole episodes, seeds "
          f"{args.train_seed}..{args.train_seed + cb.episodes}) in {wall:.0f} s; saved to {out}")
    return meta


def versions() -> dict:
    import gymnasium
    import mujoco
    import stable_baselines3
    import torch

    return {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__,
            "gymnasium": gymnasium.__version__, "mujoco": mujoco.__version__}


def whole_run(summary: dict) -> tuple[float, float, float, bool]:
    """IAE (m) and control TV (N) over the whole run (the sums over its phases), the RMS error
    after 5 s (m/s) and whether every phase settled."""
    ph = summary["phases"]
    return (sum(p["iae"] for p in ph), sum(p["control_tv"] for p in ph),
            summary["rms_error_after_5s"], bool(summary["converged"]))


def evaluate(args, run: Path) -> str:
    """The held-out seeds through gym_compare's episode loop and policies; a markdown table."""
    env = gym.make(rg.ENV_ID, scenario=args.scenario, overrides=args.eval_set)
    names = ["zero (PD + FF)", "rcsmflc", "pid (tuned PI)", "ppo"]
    policies = [gym_compare.hold_zero, rg.ControllerPolicy("rcsmflc"),
                rg.ControllerPolicy("pid"), PPOPolicy(run)]
    rows = {n: [] for n in names}
    for seed in range(args.eval_seeds):
        for n, p in zip(names, policies):
            s = gym_compare.episode(env, p, seed)
            rows[n].append(whole_run(s) + (s.get("stopped"),))
        print(f"  seed {seed}: " + ", ".join(f"{n} IAE {rows[n][-1][0]:.4g}" for n in names),
              flush=True)
    head = ("| seed | " + " | ".join(f"{n} IAE m | TV N" for n in names) + " |\n|---|" +
            "---|---|" * len(names) + "\n")
    lines = []
    for i in range(args.eval_seeds):
        lines.append(f"| {i} | " + " | ".join(
            f"{rows[n][i][0]:.4g} | {rows[n][i][1]:.4g}" for n in names) + " |")
    mean = {n: np.mean([r[:3] for r in rows[n]], axis=0) for n in names}
    lines.append(f"| mean 0-{args.eval_seeds - 1} | " + " | ".join(
        f"**{mean[n][0]:.4g}** | **{mean[n][1]:.4g}**" for n in names) + " |")
    summary = ["", "| controller | mean IAE m | mean TV N | mean RMS e after 5 s m/s | IAE / PI "
               "| TV / PI | seeds where IAE < RC-SMFLC's | all phases settled | stopped |",
               "|---|---|---|---|---|---|---|---|---|"]
    for n in names:
        iae = np.array([r[0] for r in rows[n]])
        better = int(np.sum(iae < np.array([r[0] for r in rows["rcsmflc"]])))
        summary.append(
            f"| {n} | {mean[n][0]:.4g} | {mean[n][1]:.4g} | {mean[n][2]:.4g} | "
            f"{mean[n][0] / mean['pid (tuned PI)'][0]:.2f} | "
            f"{mean[n][1] / mean['pid (tuned PI)'][1]:.2f} | "
            f"{better if n != 'rcsmflc' else '-'}/{args.eval_seeds} | "
            f"{sum(r[3] for r in rows[n])}/{args.eval_seeds} | "
            f"{sum(1 for r in rows[n] if r[4])}/{args.eval_seeds} |")
    return head + "\n".join(lines) + "\n" + "\n".join(summary) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-s", type=float, default=900.0, help="training wall budget, s")
    ap.add_argument("--scenario", default="rover-rolling")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override for training only (e.g. a shorter terrain)")
    ap.add_argument("--eval-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override for the evaluation (default: none, the scenario)")
    ap.add_argument("--control-period-s", type=float, default=0.02,
                    help="how long the model's action is held, s (whole physics steps)")
    ap.add_argument("--action-cost", type=float, default=1e-3,
                    help="c of the reward, (m/s) per N (the environment's default)")
    ap.add_argument("--hide", action="append", default=[], metavar="NAME",
                    help="an observation element the model never sees (held at 0), e.g. "
                         "imu_pitch_rad, the grade's proxy the laws do not use (repeatable)")
    ap.add_argument("--gamma", type=float, default=0.98)
    ap.add_argument("--n-steps", type=int, default=2048, help="PPO's rollout length")
    ap.add_argument("--log-std-init", type=float, default=-2.0,
                    help="initial log std of the Gaussian policy, in [-1, 1] action units")
    ap.add_argument("--train-seed", type=int, default=1000,
                    help="first training episode's seed (later ones +1 each); also PPO's seed")
    ap.add_argument("--eval-seeds", type=int, default=10, help="held-out seeds 0 .. N-1")
    ap.add_argument("--out", default="/work/ppo-runs/rover-rolling", help="the run's folder")
    ap.add_argument("--eval-only", action="store_true", help="evaluate the model in --out")
    args = ap.parse_args(argv)
    if args.train_seed < args.eval_seeds:
        raise SystemExit(f"--train-seed: expected >= --eval-seeds ({args.eval_seeds}) so the "
                         f"training and held-out seeds are disjoint, got {args.train_seed}")
    try:
        if not args.eval_only:
            train(args)
        meta = json.loads((Path(args.out) / "meta.json").read_text())
        t0 = time.monotonic()
        table = evaluate(args, Path(args.out))
    except ConfigError as exc:
        raise SystemExit(str(exc)) from None
    print(f"\nPPO: {meta['env_steps']} environment steps of {meta['control_period_s'] * 1e3:g} ms "
          f"({meta['episodes_finished']} episodes, training seeds {meta['train_seeds'][0]}.."
          f"{meta['train_seeds'][1]}) in {meta['train_wall_s']:.0f} s of a {meta['budget_s']:g} s "
          f"budget; held-out seeds 0-{args.eval_seeds - 1} on {args.scenario} "
          f"(evaluated in {time.monotonic() - t0:.0f} s)\n")
    print(table)
    print(f"trained by: python {meta['command']}")
    if args.eval_only:
        print(f"evaluated by: python {' '.join(sys.argv)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
