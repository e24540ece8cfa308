# Types of vga_fmu/control.py for the compiled path (Cython, pure-Python mode): the .py
# is the one implementation, this file only declares C types.
cimport cython
from libc cimport math  # math.exp, math.asin of the .py become C calls

cpdef double clamp(double x, double lo, double hi)
cpdef double _gamma_ff(double F_ref, double num, double den, double s0)

cdef class CurrentController:
    cdef public object p
    cdef public double x_i
    cdef public double _K, _R, _P_m, _I_m, _U_max, _I_max
    cpdef list get_state(self)
    cpdef double _I_ref(self, double M_ref)
    cpdef double _u(self, double I_ref, double e)
    @cython.locals(I_ref=double, u=double)
    cpdef (double, double) output(self, double M_ref, double I)
    @cython.locals(I_ref=double, u=double, e=double, U_max=double)
    cpdef step(self, double M_ref, double I, double h)

cdef class LeadLagIntegral:
    cdef public double P, D, L, I, I_max, x, x_i
    cdef public double _h, _a
    cpdef list get_state(self)
    cpdef double _out(self, double e)
    @cython.locals(a=double)
    cpdef _step(self, double e, double h)
    @cython.locals(a=double)
    cpdef _step_frozen(self, double e, double h)

cdef class AngleController(LeadLagIntegral):
    cdef public object p
    cpdef double output(self, double gamma_ref, double gamma)
    cpdef step(self, double gamma_ref, double gamma, double h)

cdef class ForceController(LeadLagIntegral):
    cdef public object p, geometry
    cdef public double _ff_num, _ff_den, _ff_s0, _gamma_max
    @cython.locals(gm=double, ff=double)
    cpdef double output(self, double F_ref, double F_act)
    cpdef step(self, double F_ref, double F_act, double h)
