# Types of vga_fmu/actuator.py for the compiled path (Cython, pure-Python mode).
cimport cython
from libc cimport math  # math.ceil of the .py becomes a C call
from vga_fmu.control cimport AngleController, CurrentController, ForceController
from vga_fmu.converter cimport Converter
from vga_fmu.drive cimport Drive
from vga_fmu.kinematics cimport Kinematics

ctypedef (double, double, double, double, double, double) signals_t

cdef class Actuator:
    cdef public object geometry
    cdef public Kinematics kinematics
    cdef public Drive drive
    cdef public CurrentController current
    cdef public AngleController angle
    cdef public ForceController force
    cdef public double dt_control, E_elec
    cdef public Converter converter
    cdef public double W_mech, _l, _dalpha, _F_hold, _gd_hold, _dF_hold, _dF, _M_hold, _s_end, _s_set
    cdef public bint _hold
    cdef public object _memo
    cdef public double _gamma_max, _reach_alpha, _F_min, _F_max
    @cython.locals(d=Drive, s=list)
    cpdef list get_state(self)
    @cython.locals(d=Drive, c=Converter)
    cpdef tuple energy_terms(self)
    cpdef double spring_energy(self, double alpha)
    cpdef (double, double) reach(self, double alpha)
    @cython.locals(F_min=double, F_max=double, gm=double)
    cpdef int saturation(self, double F_ref, double alpha, double gamma_ref, bint ongoing=*)
    cpdef bint holds(self, double F_ref, double F, double Md)
    @cython.locals(s=double)
    cpdef _wheel_jump(self, double F, double alpha)
    @cython.locals(d=Drive, F=double, Md=double, g_ref=double, M_ref=double, U=double, I_ref=double)
    cpdef signals_t _outputs(self, double F_ref, double alpha)
    @cython.locals(y=signals_t)
    cpdef signals_t outputs(self, double F_ref, double alpha)
    @cython.locals(d=Drive, F=double, Md=double, g_ref=double, M_ref=double, U=double, I0=double, _=double,
                   E=double)
    cpdef _advance_states(self, double F_ref, double alpha, signals_t y, double h)
    @cython.locals(n=long, hs=double, y=signals_t, j=long, s=double, F_ref_s=double, alpha_s=double)
    cpdef advance(self, double F_ref, double alpha, double h, double dF_ref=*, double dalpha=*)
