"""One-line argument errors for every bound function instead of pybind11's overload dump.

When no overload of a C++ function accepts the arguments, pybind11 raises a TypeError that lists the whole
signature and the call ("incompatible function arguments. The following argument types are supported: ...").
That names neither the argument at fault nor what it would have accepted. Every function and method of
`stereorig._core` is wrapped here: a call that succeeds costs one try block; a call that pybind11 refuses is
diagnosed against the signature pybind11 printed, and the error names the first argument at fault, what it
expects (an integer in C int range, a number, a string, a bool, a stereorig class) and what it got:

    num_disparities: expected an integer in [-2147483648, 2147483647], got 1099511627776

Wrong types stay TypeError, values out of range become ValueError (as the library's own checks).
"""

from __future__ import annotations

import functools
import operator
import os
import re
from types import ModuleType
from typing import Any, Callable, Dict, List, Optional, Tuple

from stereorig import _core

INT_MIN, INT_MAX = -(2**31), 2**31 - 1
_REFUSED = ("incompatible function arguments", "incompatible constructor arguments")


def _split_params(text: str) -> List[str]:
    """Top-level comma split of a parameter list (brackets and quotes nest)."""
    parts, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i].strip())
            start = i + 1
    if text[start:].strip():
        parts.append(text[start:].strip())
    return parts


def _signatures(message: str) -> List[List[Tuple[str, str, bool]]]:
    """Each overload pybind11 listed as [(name, annotation, has_default)]."""
    out = []
    for line in message.splitlines():
        m = re.match(r"\s*\d+\. [^(]*\((.*)\)( -> .*)?$", line)
        if not m:
            continue
        params = []
        for p in _split_params(m.group(1)):
            if p in ("*", "/") or p.startswith("*"):
                continue
            name, _, rest = p.partition(":")
            annotation, eq, _default = rest.partition(" = ")
            params.append((name.strip(), annotation.strip(), bool(eq)))
        out.append(params)
    return out


def _kind(value: Any) -> str:
    return type(value).__name__


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 24 else f"{text[:10]}...({len(text)} digits)"


def _check(name: str, annotation: str, value: Any) -> Optional[Exception]:
    """The error for `value` as this parameter, or None when pybind11 would take it."""
    if "SupportsInt" in annotation:
        if isinstance(value, float) or not hasattr(value, "__index__"):
            return TypeError(f"{name}: expected an integer, got {_kind(value)}")
        v = operator.index(value)
        if not -(2**63) <= v < 2**64:
            return ValueError(f"{name}: expected an integer of at most 64 bits, got {_short(v)}")
        if not INT_MIN <= v <= INT_MAX:  # a 64-bit parameter would have taken it: this one is a C int
            return ValueError(f"{name}: expected an integer in [{INT_MIN}, {INT_MAX}], got {v}")
        return None
    if "SupportsFloat" in annotation:
        if isinstance(value, (str, bytes)) or not (hasattr(value, "__float__") or hasattr(value, "__index__")):
            return TypeError(f"{name}: expected a number, got {_kind(value)}")
        try:
            float(value)
        except OverflowError:
            return ValueError(f"{name}: expected a number within float range, got {_short(value)}")
        return None
    if annotation == "str":
        return None if isinstance(value, str) else TypeError(f"{name}: expected a str, got {_kind(value)}")
    if annotation == "bool":
        ok = isinstance(value, bool) or type(value).__name__ == "bool_"
        return None if ok else TypeError(f"{name}: expected True or False, got {_kind(value)}")
    m = re.fullmatch(r"stereorig\._core\.(\w+)", annotation)
    if m:
        ok = any(c.__name__ == m.group(1) for c in type(value).__mro__)
        return None if ok else TypeError(f"{name}: expected a stereorig.{m.group(1)}, got {_kind(value)}")
    return None  # object / typing.Any / containers: converted inside the function, which names its own errors


def integer(value: Any, name: str, lo: int, hi: int) -> int:
    """``value`` as an int in [lo, hi] (numpy integers too, not bool); TypeError/ValueError naming ``name``."""
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise TypeError(f"{name}: expected an integer, got {_kind(value)}")
    number = operator.index(value)
    if not lo <= number <= hi:
        raise ValueError(f"{name}: expected {lo} to {hi}, got {_short(number)}")
    return number


def real(value: Any, name: str) -> float:
    """``value`` as a float (numpy numbers too, not strings); TypeError/ValueError naming ``name``."""
    error = _check(name, "SupportsFloat", value)
    if error is not None:
        raise error
    return float(value)


def _diagnose(function: str, message: str, args: Tuple[Any, ...], kwargs: Dict[str, Any]) -> Optional[Exception]:
    overloads = _signatures(message)
    if len(overloads) != 1:
        return None  # several overloads: pybind11's list of them is the clearest answer
    params = overloads[0]
    names = [p[0] for p in params]
    if len(args) > len(params):
        return TypeError(f"{function}: takes at most {len(params)} arguments, got {len(args)}")
    given = dict(zip(names, args))
    for key, value in kwargs.items():
        if key not in names:
            return TypeError(f"{function}: no argument named {key!r} (arguments: {', '.join(names)})")
        if key in given:
            return TypeError(f"{function}: {key} given twice")
        given[key] = value
    for name, annotation, has_default in params:
        if name not in given:
            if not has_default:
                return TypeError(f"{function}: missing argument {name}")
            continue
        error = _check(name, annotation, given[name])
        if error is not None:
            return error
    for name, annotation, _ in params:  # in range for an int, but an unsigned one (a seed, a count)
        if "SupportsInt" in annotation and name in given and operator.index(given[name]) < 0:
            return ValueError(f"{name}: expected a non-negative integer, got {operator.index(given[name])}")
    return None


def _wrap(function: Callable[..., Any], qualname: str, constructor: bool = False) -> Callable[..., Any]:
    @functools.wraps(function)
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            return function(*args, **kwargs)
        except TypeError as e:
            text = str(e)
            if not any(r in text for r in _REFUSED):
                raise
            # A constructor's signature is printed without self.
            error = _diagnose(qualname, text, args[1:] if constructor else args, kwargs)
            if error is None:
                raise
            raise error from None

    return call


def _is_bound(value: Any) -> bool:
    return type(value).__name__ in ("builtin_function_or_method", "instancemethod")


def install(core: ModuleType) -> None:
    """Wrap the module's functions and its classes' methods (not when generating stubs, which read the
    pybind11 signatures: STEREORIG_STUBGEN=1)."""
    if os.environ.get("STEREORIG_STUBGEN") or getattr(core, "_arguments_installed", False):
        return
    for name, value in list(vars(core).items()):
        if name.startswith("__"):
            continue
        if _is_bound(value):
            setattr(core, name, _wrap(value, name))
        elif isinstance(value, type) and not issubclass(value, BaseException) and not hasattr(value, "__members__"):
            for attr, member in list(vars(value).items()):
                if isinstance(member, staticmethod) and _is_bound(member.__func__):
                    setattr(value, attr, staticmethod(_wrap(member.__func__, f"{name}.{attr}")))
                elif _is_bound(member) and (attr == "__init__" or not attr.startswith("__")):
                    init = attr == "__init__"
                    setattr(value, attr, _wrap(member, name if init else f"{name}.{attr}", constructor=init))
    core._arguments_installed = True  # type: ignore[attr-defined]


install(_core)  # on import: stereorig/__init__.py imports this module first
