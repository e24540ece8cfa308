# Types of vga_fmu/converter.py for the compiled path (Cython, pure-Python mode): the .py is
# the one implementation, this file only declares C types.
cimport cython

cdef class Converter:
    cdef public object p
    cdef public bint regenerative
    cdef public double _U, _R2, _c_sw, _P0, _P_max
    cdef public double E_bus, E_loss, E_dump, t_over
    cpdef list get_state(self)
    cpdef double U_limit(self, double I)
    cpdef double loss_power(self, double I)
    cpdef double bus_power(self, double P_elec, double I)
    @cython.locals(loss=double, E=double)
    cpdef sample(self, double E_term, double I0, double I1, double h)
