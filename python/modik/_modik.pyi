"""Type stubs of the compiled part of modik (see the docstrings for what each does)."""

import os
from typing import Any, Iterator, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]
PathLike = Union[str, os.PathLike]
# solver parameters: the fields of `modik solve --params` as a dict, or a RON file
Params = Union[Mapping[str, Any], PathLike, None]

class Robot:
    def __init__(
        self,
        source: PathLike,
        base: Optional[str] = None,
        tip: Optional[str] = None,
        package_path: Sequence[PathLike] = ...,
    ) -> None: ...
    @staticmethod
    def from_assembly(
        path: PathLike,
        catalog: Optional[PathLike] = None,
        base: Optional[str] = None,
        tip: Optional[str] = None,
        package_path: Sequence[PathLike] = ...,
    ) -> "Robot": ...
    @property
    def name(self) -> str: ...
    @property
    def base_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def joint_types(self) -> list[str]: ...
    @property
    def lower(self) -> FloatArray: ...
    @property
    def upper(self) -> FloatArray: ...
    @property
    def family(self) -> Optional[str]: ...
    def family_with_lock(self, lock: Mapping[str, float]) -> Optional[str]: ...
    def fk(self, q: ArrayLike) -> FloatArray: ...
    def jacobian(self, q: ArrayLike) -> FloatArray: ...
    def within_limits(self, q: ArrayLike, tol: float = 1e-9) -> bool: ...
    def urdf(self) -> str: ...
    def ik(
        self,
        target: ArrayLike,
        *,
        axis: Optional[ArrayLike] = None,
        tool_axis: Optional[ArrayLike] = None,
        mode: Optional[str] = None,
        seed: Optional[int] = None,
        params: Params = None,
        lock: Optional[Mapping[str, float]] = None,
        position_tol: Optional[float] = None,
        orientation_tol: Optional[float] = None,
        collision: Union[bool, "CollisionChecker", None] = None,
        collision_free_only: bool = False,
    ) -> "IkResult": ...
    def ik_batch(
        self,
        targets: ArrayLike,
        *,
        axis: Optional[ArrayLike] = None,
        tool_axis: Optional[ArrayLike] = None,
        threads: Optional[int] = None,
        mode: Optional[str] = None,
        seed: Optional[int] = None,
        params: Params = None,
        lock: Optional[Mapping[str, float]] = None,
        position_tol: Optional[float] = None,
        orientation_tol: Optional[float] = None,
        collision: Union[bool, "CollisionChecker", None] = None,
        collision_free_only: bool = False,
    ) -> list["IkResult"]: ...
    def collision_checker(
        self,
        *,
        safety_margin: float = 0.0,
        obstacles: Optional[PathLike] = None,
        acm: Optional[PathLike] = None,
        acm_samples: int = 10000,
        acm_seed: int = 0,
        disable_never_colliding: bool = False,
        mesh: str = "convex_hull",
    ) -> "CollisionChecker": ...
    def collide(self, q: ArrayLike) -> "CollisionResult": ...
    def dynamics(
        self, *, gravity: Optional[ArrayLike] = None, allow_missing_inertials: bool = False
    ) -> "Dynamics": ...
    def rnea(
        self, q: ArrayLike, qd: Optional[ArrayLike] = None, qdd: Optional[ArrayLike] = None
    ) -> FloatArray: ...
    def gravity(self, q: ArrayLike) -> FloatArray: ...
    def mass_matrix(self, q: ArrayLike) -> FloatArray: ...

class IkResult:
    @property
    def q(self) -> FloatArray: ...
    @property
    def position_error(self) -> FloatArray: ...
    @property
    def orientation_error(self) -> FloatArray: ...
    @property
    def sigma_min(self) -> FloatArray: ...
    @property
    def singular(self) -> BoolArray: ...
    @property
    def collision_free(self) -> Optional[BoolArray]: ...
    @property
    def dropped(self) -> int: ...
    @property
    def continuum(self) -> bool: ...
    @property
    def method(self) -> str: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def families(self) -> list[dict[str, Any]]: ...
    @property
    def family(self) -> IntArray: ...
    @property
    def local_optima(self) -> FloatArray: ...
    @property
    def seconds(self) -> float: ...
    @property
    def stats(self) -> dict[str, Optional[float]]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: int) -> "Solution": ...
    def __iter__(self) -> Iterator["Solution"]: ...

class Solution:
    @property
    def q(self) -> FloatArray: ...
    position_error: float
    orientation_error: float
    sigma_min: float
    singular: bool
    collision_free: Optional[bool]
    contact: Optional[tuple[str, str, float]]

class CollisionChecker:
    def check(self, q: ArrayLike) -> "CollisionResult": ...
    def is_collision_free(self, q: ArrayLike) -> bool: ...
    @property
    def checked_pairs(self) -> list[tuple[str, str]]: ...
    @property
    def allowed_pairs(self) -> list[tuple[str, str, str]]: ...
    @property
    def safety_margin(self) -> float: ...
    def acm_ron(self) -> str: ...
    def srdf(self) -> str: ...

class CollisionResult:
    collision_free: bool
    pairs: list[tuple[str, str, float]]
    allowed: list[tuple[str, str]]
    def __bool__(self) -> bool: ...

class Dynamics:
    def rnea(
        self, q: ArrayLike, qd: Optional[ArrayLike] = None, qdd: Optional[ArrayLike] = None
    ) -> FloatArray: ...
    def gravity(self, q: ArrayLike) -> FloatArray: ...
    def mass_matrix(self, q: ArrayLike) -> FloatArray: ...
    @property
    def gravity_vector(self) -> tuple[float, float, float]: ...
    @property
    def moving_mass(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...

def pose_seed(seed: int, index: int) -> int: ...

class Catalog:
    def __init__(self, path: PathLike) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def modules(self) -> list[str]: ...
    def enumerate(
        self,
        inventory: PathLike,
        *,
        min_dof: int = 1,
        max_dof: Optional[int] = None,
        optional_base: bool = False,
        optional_tool: bool = False,
        no_adjacent_links: bool = False,
        continuous_steps: int = 4,
        limit: Optional[int] = None,
    ) -> "Enumeration": ...

class Enumeration:
    def __iter__(self) -> "Enumeration": ...
    def __next__(self) -> "Assembly": ...
    def count(self) -> int: ...

class Assembly:
    @property
    def id(self) -> int: ...
    @property
    def dof(self) -> int: ...
    @property
    def clockings(self) -> list[int]: ...
    name: str
    modules: list[str]
    kinematic_class: str
    signature: str
    def urdf(self) -> str: ...
    def robot(
        self,
        base: Optional[str] = None,
        tip: Optional[str] = None,
        package_path: Sequence[PathLike] = ...,
    ) -> Robot: ...

def plan(
    robot: Robot,
    targets: ArrayLike,
    *,
    cost: str = "energy",
    duration: Optional[float] = None,
    samples: int = 50,
    start: Optional[ArrayLike] = None,
    branches: Optional[Sequence[int]] = None,
    exhaustive: bool = False,
    collision: Union[bool, CollisionChecker, None] = None,
    lock: Optional[Mapping[str, float]] = None,
    mode: Optional[str] = None,
    seed: Optional[int] = None,
    params: Params = None,
    dynamics: Optional[Dynamics] = None,
    threads: Optional[int] = None,
) -> dict[str, Any]: ...
