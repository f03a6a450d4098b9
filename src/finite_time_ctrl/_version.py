"""The version of finite_time_ctrl, read by the build (pyproject.toml)."""

__version__ = "0.1.0"
