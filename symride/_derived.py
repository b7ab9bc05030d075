"""Caches of values derived from an object, owned by the module that derives them.

A value computed from an object and worth keeping (the compiled functions of
a symbolic model, the modal expansion of a numeric model's receptance, the
nonlinear links of a numeric model) lives in one :class:`DerivedCache` per
quantity, a module-level object of the module that computes it.  Nothing is
written into the object's ``__dict__``, so

* each cache has one owner, who alone puts entries in (no other module's
  keys share it) and documents what it keeps;
* a new object starts with no entries: a copy with other matrices
  (:meth:`NumericModel.with_link_coefficients
  <symride.numeric.NumericModel.with_link_coefficients>`) is another key,
  and nothing needs popping;
* pickling an object (a model sent to a worker process) ships none of its
  caches; the worker derives what it needs once, into its own caches;
* an entry lives as long as its object (weak keys) and a cache holds at
  most *maxsize* objects, *max_keys* entries each (oldest out first).

A cached value must not refer to its object (or the weak key never dies):
the owner keeps what the value needs, not the object.

Threads: lookups and stores take the cache's lock; the value is built
outside it (a build may read other caches), and when two threads build the
same entry at once the first stored is kept and returned to both, so every
caller sees one object.  A forked child process gets a fresh lock.
"""

from __future__ import annotations

import os
import threading
import weakref
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

__all__ = ["DerivedCache"]

T = TypeVar("T")

#: the caches alive, for the fork handler (weakly: a cache made in a test goes when the test does)
_CACHES: weakref.WeakSet = weakref.WeakSet()


class DerivedCache:
    """Values derived from objects, kept while each object lives (module notes).

    Parameters
    ----------
    what : str
        What the cache holds (its repr and error messages).
    maxsize : int
        Most objects with entries at once; the one that got its first entry
        longest ago goes first.
    max_keys : int
        Most entries per object (for values keyed by, say, an input index).

    Examples
    --------
    >>> class Box:
    ...     pass
    >>> squares = DerivedCache("squares of a box", maxsize=4)
    >>> box = Box()
    >>> squares.get(box, lambda: [4], key=2)
    [4]
    >>> squares.get(box, lambda: [0], key=2)          # a hit: the stored value, not built again
    [4]
    >>> squares.builds, squares.hits, len(squares)
    (1, 1, 1)
    >>> del box
    >>> len(squares)                                  # the entry went with its object
    0
    """

    def __init__(self, what: str, *, maxsize: int = 256, max_keys: int = 64):
        if maxsize < 1 or max_keys < 1:
            raise ValueError(f"cache of {what}: maxsize and max_keys must be >= 1, got {maxsize}, {max_keys}")
        self.what = what
        self.maxsize = maxsize
        self.max_keys = max_keys
        #: values built (misses) and lookups answered from the cache, since made or cleared
        self.builds = 0
        self.hits = 0
        self._entries: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._lock = threading.Lock()
        _CACHES.add(self)

    def get(self, owner: object, build: Callable[[], T], key: Hashable = None) -> T:
        """The value for *owner* and *key*, built by ``build()`` on the first call and kept.

        Parameters
        ----------
        owner : object
            What the value is derived from (weakly referenced, hashed by identity or its own hash).
        build : callable
            Computes the value; called outside the lock, at most once per entry in one thread.
        key : hashable, optional
            Which of the owner's values (None for the only one).
        """
        with self._lock:
            slot = self._entries.get(owner)
            if slot is not None and key in slot:
                self.hits += 1
                return slot[key]
        value = build()
        with self._lock:
            self.builds += 1
            return self._store(owner, key, value, replace=False)

    def replace(self, owner: object, value: Any, key: Hashable = None) -> None:
        """Put *value* in place of the entry (say, a modal expansion checked over a wider range)."""
        with self._lock:
            self._store(owner, key, value, replace=True)

    def peek(self, owner: object, key: Hashable = None, default: Any = None) -> Any:
        """The stored value, or *default* when there is none (nothing is built or counted)."""
        with self._lock:
            slot = self._entries.get(owner)
            return slot.get(key, default) if slot is not None else default

    def clear(self) -> None:
        """Drop every entry and zero the counters."""
        with self._lock:
            self._entries.clear()
            self.builds = self.hits = 0

    def __len__(self) -> int:
        """Number of objects with entries."""
        with self._lock:
            return len(self._entries)

    def __repr__(self) -> str:
        return f"<DerivedCache of {self.what}: {len(self)} objects, {self.builds} built, {self.hits} hits>"

    def _store(self, owner, key, value, *, replace: bool):
        slot = self._entries.get(owner)
        if slot is None:
            while len(self._entries) >= self.maxsize:
                del self._entries[next(iter(self._entries.keys()))]
            slot = self._entries[owner] = {}
        elif key in slot and not replace:
            return slot[key]  # another thread stored it first: one object for all
        while key not in slot and len(slot) >= self.max_keys:
            del slot[next(iter(slot))]
        slot[key] = value
        return value

    def _after_fork(self) -> None:
        self._lock = threading.Lock()


def _reset_locks_after_fork() -> None:
    """A forked child may have copied a lock another thread held: give every cache a new one."""
    for cache in list(_CACHES):
        cache._after_fork()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_reset_locks_after_fork)
