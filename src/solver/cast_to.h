// dynamic_cast<T*>(object), cheaply when the object is exactly a T: a cast down Thyra's deep
// hierarchy of virtual bases costs ~450 instructions (as much as a third of a 20-element block
// solve, or of a norm of a few hundred values), typeid and the most-derived address
// (offset-to-top in the vtable) a few.
#pragma once

#include <type_traits>
#include <typeinfo>

namespace pipelay {
namespace solver_detail {

template <class T, class Base>
T* castTo(Base* object) {
  using Void = std::conditional_t<std::is_const<Base>::value, const void, void>;
  if (object != nullptr && typeid(*object) == typeid(T))
    return static_cast<T*>(dynamic_cast<Void*>(object));
  return dynamic_cast<T*>(object);
}

// The same for references: throws std::bad_cast when the object is not a T.
template <class T, class Base>
T& castTo(Base& object) {
  T* cast = castTo<T>(&object);
  if (cast == nullptr) throw std::bad_cast();
  return *cast;
}

}  // namespace solver_detail
}  // namespace pipelay
