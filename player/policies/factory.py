"""Keeper policies by name: learned, handcoded, handcoded-untuned, hold, random, remote, or
module:Class."""

from __future__ import annotations

import argparse
import importlib

from player.policies import remote
from player.policies.base import KeeperPolicy
from player.policies.handcoded import TUNED, UNTUNED, HandCodedPolicy
from player.policies.simple import HoldPolicy, RandomPolicy

KEEPER_POLICIES = ("learned", "handcoded", "handcoded-untuned", "hold", "random", "remote")


def add_policy_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the built-in policies, and the learner's own when it is importable."""
    g = parser.add_argument_group("hand-coded policy")
    g.add_argument("--hand-alpha", type=float, default=None, help="alpha (tuned 4, untuned 3)")
    g.add_argument("--hand-beta", type=float, default=None, help="beta (tuned 90, untuned 50)")
    g.add_argument("--hand-threshold", type=float, default=4.0,
                   help="hold while dist(K1,T1) exceeds this (paper 4 m, original code 5 m)")
    remote.add_arguments(parser)
    try:
        from player.policies.learned import add_arguments
    except ImportError:
        return
    add_arguments(parser)


def make_keeper_policy(name: str, args: argparse.Namespace) -> KeeperPolicy:
    """Build the policy ``name``; ``module:Class`` loads a user class (``Class(args)`` or ``Class()``)."""
    if name == "random":
        return RandomPolicy(getattr(args, "seed", None))
    if name == "hold":
        return HoldPolicy()
    if name == "remote":
        return remote.RemotePolicy(args)
    if name in ("handcoded", "handcoded-untuned"):
        alpha, beta = TUNED if name == "handcoded" else UNTUNED
        if getattr(args, "hand_alpha", None) is not None:
            alpha = args.hand_alpha
        if getattr(args, "hand_beta", None) is not None:
            beta = args.hand_beta
        return HandCodedPolicy(args.keepers, args.takers, alpha, beta,
                               getattr(args, "hand_threshold", 4.0))
    if name == "learned":
        try:
            from player.policies.learned import LearnedPolicy
        except ImportError as e:
            raise SystemExit(f"keeper: the learned policy is not available ({e}); "
                             f"use --policy handcoded, hold or random") from e
        return LearnedPolicy.from_args(args)
    if ":" in name:
        mod_name, _, cls_name = name.partition(":")
        try:
            cls = getattr(importlib.import_module(mod_name), cls_name)
        except (ImportError, AttributeError) as e:
            raise SystemExit(f"keeper: cannot load policy {name!r}: {e}") from e
        try:
            return cls(args)
        except TypeError:
            return cls()
    raise SystemExit(f"keeper: unknown policy {name!r}; choose one of "
                     f"{', '.join(KEEPER_POLICIES)} or module:Class")
