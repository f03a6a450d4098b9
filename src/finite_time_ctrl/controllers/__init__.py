"""The controllers of [SuZheng2011]_: FIDC and the three it is compared with.

All four share the :class:`Controller` contract.
"""

from .base import Controller
from .cfpd_plus import CFPDPlus
from .ctsm import CTSM
from .fidc import FIDC
from .idc import IDC

__all__ = ["CFPDPlus", "CTSM", "Controller", "FIDC", "IDC"]
