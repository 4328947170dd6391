/* iceshear: registry of ContactTally objects, one per LAMMPS instance */

#include "contact_tally.h"
#include <map>

namespace Iceshear {

ContactTally & ContactTally::of(LAMMPS_NS::LAMMPS *lmp)
{
    // function-local static: constructed on first use, safe across translation units
    static std::map<LAMMPS_NS::LAMMPS*, ContactTally*> registry;
    ContactTally *& t = registry[lmp];
    if (!t) t = new ContactTally();
    return *t;
}

} // namespace Iceshear
