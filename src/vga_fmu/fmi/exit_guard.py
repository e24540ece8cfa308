"""Work around pythonfmu 0.7's use after free at process exit (Linux, Python hosts).

The native part of every pythonfmu FMU (``binaries/linux64/<model>.so``, pythonfmu
0.7.0, ``PySlaveInstance.cpp``) keeps the interpreter holder in a namespace-scope
``std::shared_ptr<PyState> pyState`` and resets it from a library destructor
(``__attribute__((destructor)) onLibraryUnload`` -> ``finalizePythonInterpreter``,
``pyState = nullptr``). When the host unloads the library before exit (dlclose)
that is harmless: the library destructor runs before the C++ static destructors.
When the library is still loaded at ``exit()`` the order is reversed: the static
destructor of ``pyState`` runs first (an exit handler) and frees the control
block, then ``_dl_fini`` runs the library destructor, which assigns to the
destroyed ``shared_ptr`` and releases the freed block a second time: it reads the
use count in freed memory and decrements it. glibc never unloads the first
pythonfmu binary loaded in a process (it marks it NODELETE: it defines the
``STB_GNU_UNIQUE`` C++ symbols every later copy binds to), so every process that
instantiated a pythonfmu FMU does this at exit, whatever the host. Mostly the
write lands in a free chunk and nothing shows; when that chunk sits in one of
malloc's bins the write corrupts its links and the process aborts after all its
work is done ("corrupted double-linked list", SIGABRT, exit 134). valgrind shows
it in every such process ("Invalid read of size 4 ... finalizePythonInterpreter
... inside a block of size 128 free'd ... by __run_exit_handlers").
docs/vehicle-integration.md, "libcosim: abort at exit", has the evidence;
``tools/upstream/libcosim_exit/repro.py`` reproduces it with two trivial FMUs.

:func:`release` calls each loaded pythonfmu binary's own (exported)
``finalizePythonInterpreter`` while ``pyState`` is still alive; the exit-time
destructor then finds it empty and does nothing. :func:`install` registers that
for interpreter shutdown (``atexit``), so it runs after everything the host does.
In a Python host the interpreter belongs to the host (pythonfmu's ``PyState`` sees
``Py_IsInitialized()`` and does nothing), so releasing it is safe at any time, even
with FMU instances alive; a later instantiation creates a new, equally empty
holder. In a C host pythonfmu owns the interpreter and releasing it would
finalise Python under the running FMUs: both functions do nothing there (the
interpreter's main thread is not the process's main thread), and on other systems
than Linux (on Windows the DLL's ``DllMain`` runs before its static destructors).

Standard library only, so that a host script and an FMU can both use it.
"""

from __future__ import annotations

import atexit
import ctypes
import os
import sys
import threading

#: the pythonfmu 0.7 (and pythonfmu3 0.3) export that resets the interpreter holder
SYMBOL = "finalizePythonInterpreter"
#: an FMU binary's own instantiation entry: FMI 2.0 (pythonfmu) or FMI 3.0 (pythonfmu3, the same
#: static ``pyState`` and library destructor, hence the same defect at exit)
INSTANTIATE = (b"fmi2Instantiate", b"fmi3InstantiateCoSimulation")
#: marks the process once install() has registered the hook (several FMUs may bundle this module)
_MARK = "_pythonfmu_exit_guard_installed"


class _PhdrInfo(ctypes.Structure):
    _fields_ = [("dlpi_addr", ctypes.c_void_p), ("dlpi_name", ctypes.c_char_p)]  # the rest is unused


class _DlInfo(ctypes.Structure):
    _fields_ = [("dli_fname", ctypes.c_char_p), ("dli_fbase", ctypes.c_void_p),
                ("dli_sname", ctypes.c_char_p), ("dli_saddr", ctypes.c_void_p)]


_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(_PhdrInfo), ctypes.c_size_t, ctypes.c_void_p)


def applies() -> bool:
    """True where release() acts: Linux, and an interpreter started by the host (Python host)."""
    return sys.platform.startswith("linux") and threading.main_thread().native_id == os.getpid()


def _libc():
    """The C library's dynamic-linker functions, typed."""
    libc = ctypes.CDLL(None)
    libc.dlopen.restype = ctypes.c_void_p
    libc.dlopen.argtypes = [ctypes.c_char_p, ctypes.c_int]
    libc.dlsym.restype = ctypes.c_void_p
    libc.dlsym.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    libc.dlclose.argtypes = [ctypes.c_void_p]
    libc.dladdr.argtypes = [ctypes.c_void_p, ctypes.POINTER(_DlInfo)]
    return libc


def _loaded_objects() -> list[bytes]:
    """Names of the loaded shared objects, exactly as the dynamic linker knows them."""
    libc = ctypes.CDLL(None)
    names: list[bytes] = []

    def collect(info, _size, _data):
        name = info.contents.dlpi_name
        if name:
            names.append(name)
        return 0

    libc.dl_iterate_phdr(_CALLBACK(collect), None)
    return names


def pythonfmu_binaries() -> list[str]:
    """The loaded shared objects that define pythonfmu's ``finalizePythonInterpreter`` and
    ``fmi2Instantiate`` or ``fmi3InstantiateCoSimulation`` themselves (an FMU binary built by
    pythonfmu 0.7 or pythonfmu3)."""
    libc = _libc()
    found = []
    for name in dict.fromkeys(_loaded_objects()):
        handle = libc.dlopen(name, os.RTLD_NOW | os.RTLD_NOLOAD)  # the loaded object, never a new load
        if not handle:
            continue
        try:
            addr = libc.dlsym(handle, SYMBOL.encode())
            info = _DlInfo()
            if addr and any(libc.dlsym(handle, sym) for sym in INSTANTIATE) \
                    and libc.dladdr(addr, ctypes.byref(info)) \
                    and info.dli_fname == name:  # its own definition, not a dependency's
                found.append(os.fsdecode(name))
        finally:
            libc.dlclose(handle)  # drop the reference dlopen added
    return found


def release() -> list[str]:
    """Reset the interpreter holder of every loaded pythonfmu binary now; the binaries released.

    Does nothing (returns []) where it does not apply (see :func:`applies`)."""
    if not applies():
        return []
    libc = _libc()
    done = []
    for path in pythonfmu_binaries():
        handle = libc.dlopen(os.fsencode(path), os.RTLD_NOW | os.RTLD_NOLOAD)
        if not handle:
            continue
        try:
            ctypes.CFUNCTYPE(None)(libc.dlsym(handle, SYMBOL.encode()))()
            done.append(path)
        finally:
            libc.dlclose(handle)
    return done


#: set to 0 to keep the project's FMUs from installing the guard (to see the defect)
ENV_SWITCH = "VGA_FMU_EXIT_GUARD"


def install() -> bool:
    """Register :func:`release` to run at interpreter shutdown, once per process.

    Every project FMU calls this when it is instantiated (``VgaSlave``), so any
    Python host is covered; ``VGA_FMU_EXIT_GUARD=0`` turns that off. True if the
    hook is (now or already) registered; False where it does not apply."""
    if not applies() or os.environ.get(ENV_SWITCH, "1") == "0":
        return False
    if not getattr(sys, _MARK, False):
        atexit.register(release)
        setattr(sys, _MARK, True)
    return True
