#pragma once
// Internal: the Ipopt application set-up shared by every Ipopt call of the library.
#include <string>

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>

namespace magtensor::detail {

// print_level 0 and no banner; exact Hessian (every problem here provides it); tolerances
// tight enough for 1e-6 recovery on noise-free data.
Ipopt::SmartPtr<Ipopt::IpoptApplication> makeIpopt(double tol, bool quadratic);
std::string ipoptStatusName(Ipopt::ApplicationReturnStatus status);
bool ipoptSucceeded(Ipopt::ApplicationReturnStatus status);

}  // namespace magtensor::detail
