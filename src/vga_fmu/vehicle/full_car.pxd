# Types of vga_fmu/vehicle/full_car.py for the compiled path (Cython, pure-Python mode): the .py is
# the one implementation, this file only declares C types.
cimport cython
from vga_fmu.linear cimport affine, dot

cdef class FullCar:
    cdef public object p
    cdef public double dt_vehicle
    cdef public object A, B, _A_acc, _B_acc
    cdef public list x
    cdef public dict _cache
    cdef public object _es
    cdef public double _F0, _k_t, _c_t, _MR, _l, _x_seat, _y_seat
    cpdef list get_state(self)
    @cython.locals(q=list, v=list, s0=double, s1=double, s2=double, s3=double, MR=double, l=double)
    cpdef tuple state_outputs(self)
    @cython.locals(x=list, F0=double, u=list, z2=double, th2=double, ph2=double, k_t=double, c_t=double)
    cpdef tuple direct_outputs(self, object F_act, object z_r, object dz_r, double a_x, double a_y)
    @cython.locals(m=tuple)
    cpdef tuple _step_map(self, double h)
