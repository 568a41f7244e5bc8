"""Type stubs of the native module famsim._famsim (see crates/famsim-py/src/lib.rs)."""

from typing import Any, Dict, List, Optional, Tuple

class ParameterError(ValueError):
    """Bad input; the field's full path, the file, the value and the allowed range."""

    time_s: Optional[float]
    state: Optional[str]

    message: str
    file: Optional[str]
    field: Optional[str]
    value: Optional[float]
    allowed: Optional[str]

class SimulationError(RuntimeError):
    """Valid input the model cannot run, or an internal error."""

    time_s: Optional[float]
    state: Optional[str]

    message: str
    file: Optional[str]
    field: Optional[str]
    value: Optional[float]
    allowed: Optional[str]

def run(
    path: Optional[str] = None,
    text: Optional[str] = None,
    format: str = "toml",
    base_dir: str = ".",
) -> Dict[str, Any]: ...
def sweep(
    path: Optional[str] = None,
    text: Optional[str] = None,
    format: str = "toml",
    base_dir: str = ".",
    threads: Optional[int] = None,
) -> Dict[str, Any]: ...
def fit(
    data: str, params: str, names: str, contact_surface: Optional[str] = None
) -> List[Tuple[str, str]]: ...
def optimize(spec: str) -> List[Tuple[str, str]]: ...
def kinds() -> List[Tuple[str, str]]: ...
def blocks() -> List[Tuple[str, str, str, str]]: ...
def _panic_for_tests(message: str) -> None: ...

class NativeMuscle:
    @staticmethod
    def load(
        path: Optional[str] = None,
        text: Optional[str] = None,
        format: str = "json",
        base_dir: str = ".",
    ) -> "NativeMuscle": ...
    @property
    def file(self) -> str: ...
    def threshold_pressure_pa(self) -> float: ...
    def strain_domain(self) -> Tuple[float, float]: ...
    def force_n(self, strain: bytes, pressure_pa: bytes) -> bytes: ...
    def net_force_n(self, strain: bytes, pressure_pa: bytes, friction: Optional[str]) -> bytes: ...
    def volume_m3(self, strain: bytes) -> bytes: ...
    def blocked_force_n(self, pressure_pa: bytes, friction: Optional[str]) -> bytes: ...
    def free_strain(self, pressure_pa: bytes, friction: Optional[str]) -> bytes: ...
    def efficiency(self, strain: bytes, pressure_pa: bytes, friction: Optional[str]) -> bytes: ...
