/* src/sensor/sensor_element.c: one reported quantity of a force element ("element", "report": an axial
 * force, a drive torque), in the element's unit. It has no parameters of its own: the element
 * and its report are the target, looked up by the shared code. */
#include "sensor_kinds.h"

#include "mb/world_internal.h"

void element_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    *out = w->elements[s->element].report[s->report];
}
