// ArrayProxy<const T>: a view of zero or more values passed to a call, in
// the manner of Vulkan-Hpp's vk::ArrayProxy: one value, a braced list, a
// std::vector, a std::array or a std::span all convert to it, so
// `device.waitForFences(fence)` and `device.waitForFences({a, b})` both read
// as Vulkan-Hpp does. It refers to the caller's values for the duration of
// the call only.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <ranges>
#include <span>
#include <type_traits>

namespace softvk {

template <class T>
class ArrayProxy {
 public:
  using value_type = std::remove_const_t<T>;
  static_assert(std::is_const_v<T>, "softvk passes arrays as ArrayProxy<const T>");

  constexpr ArrayProxy() = default;
  constexpr ArrayProxy(const value_type& value) : data_(&value), size_(1) {}  // NOLINT: converts, as Vulkan-Hpp's does
  // The list lives until the end of the call's full expression, as long
  // as the proxy is used (GCC cannot see that a parameter is not stored).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Winit-list-lifetime"
#endif
  constexpr ArrayProxy(std::initializer_list<value_type> list) : data_(list.begin()), size_(list.size()) {}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
  template <class R>
    requires std::ranges::contiguous_range<const R&> && std::ranges::sized_range<const R&> &&
             std::same_as<std::ranges::range_value_t<const R&>, value_type>
  constexpr ArrayProxy(const R& range) : data_(std::ranges::data(range)), size_(std::ranges::size(range)) {}

  constexpr const value_type* data() const { return data_; }
  constexpr size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr const value_type* begin() const { return data_; }
  constexpr const value_type* end() const { return data_ + size_; }
  constexpr const value_type& operator[](size_t i) const { return data_[i]; }
  constexpr std::span<const value_type> span() const { return {data_, size_}; }

 private:
  const value_type* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace softvk
