/*---------------------------------------------------------------------------*\
  chainCore: mechanics of flexible chains of rigid slender segments
  (pure C++17 + Eigen, no OpenFOAM include)

Description
    Basic types shared by the chain core.

\*---------------------------------------------------------------------------*/
#ifndef chainCore_Types_H
#define chainCore_Types_H

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace chainCore
{

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using MatX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;
using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

//- Motion in a plane (normal +z, as in both papers) or in space
enum class Dimension { two = 2, three = 3 };

//- Error raised on invalid input to the core; the OpenFOAM layer turns it
//  into a FatalIOError naming the dictionary and entry
class InputError : public std::runtime_error
{
public:
    explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

//- Skew matrix: skew(a)*b == a.cross(b)
inline Mat3 skew(const Vec3& a)
{
    Mat3 s;
    s <<     0, -a.z(),  a.y(),
         a.z(),      0, -a.x(),
        -a.y(),  a.x(),      0;
    return s;
}

constexpr double pi = 3.14159265358979323846;

} // namespace chainCore

#endif
