# Types of vga_fmu/coupling.py for the compiled path (Cython, pure-Python mode).
cdef class InputExtrapolation:
    cdef public long n
    cdef public object u_last, du_last, pending
    cdef public double h_last
    cpdef list get_state(self)
    cpdef list slopes(self, object u)
    cpdef step(self, object u, double H, object integrate, object model)

cdef class Coupled:
    cdef public object model
    cdef public InputExtrapolation inputs
    cpdef list get_state(self)
    cpdef step(self, object u, double H)
