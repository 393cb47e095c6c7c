#pragma once
// Edits of an MJCF document in memory, for the model frugal compiles from a robot's unedited file:
// the free joint of the floating base, a floor, sites for the description's frames and contact
// points, joint equalities for mimic joints, armature, options. Pure XML (tinyxml2): the edits are
// text, so every number the file holds reaches MuJoCo's compiler as written (MuJoCo 2.2.2's own
// mj_saveLastXML writes 6 significant digits). No MuJoCo here.
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace tinyxml2 {
class XMLDocument;
class XMLElement;
}  // namespace tinyxml2

namespace frugal::model::mjcf {

class Document {
 public:
  // Parses MJCF text. <include file> elements are replaced by the included files' contents
  // (recursively; paths relative to include_dir, as MuJoCo 2.2.2 resolves them: the main file's
  // directory). Throws std::runtime_error with the reason.
  Document(const std::string& text, const std::string& include_dir);
  ~Document();
  Document(Document&&) noexcept;

  bool has_body(const std::string& body) const;
  // Inserts <freejoint name> as the body's first child; false if there is no such body.
  bool add_free_joint(const std::string& body, const std::string& name);
  // A plane at z = 0 in the world body, with a checker material of its own (for pictures).
  void add_floor(const std::string& name);
  // <site name pos quat> appended to the body (group 5: not drawn by default); false if no such body.
  bool add_site(const std::string& body, const std::string& name, const std::array<double, 3>& pos,
                const std::array<double, 4>& quat);
  // <equality><joint joint1 = follower, joint2 = driver, polycoef = "c0 c1 0 0 0", solref/>: MuJoCo's
  // joint1 − ref1 = c0 + c1 (joint2 − ref2).
  void add_joint_equality(const std::string& name, const std::string& follower, const std::string& driver, double c0,
                          double c1, const std::array<double, 2>& solref);
  // Sets solref of the existing <equality><joint joint1 = follower>; false if none.
  bool set_joint_equality_solref(const std::string& follower, const std::array<double, 2>& solref);
  // Sets an attribute of <joint name>; false if there is no such joint element.
  bool set_joint_attribute(const std::string& joint, const std::string& attribute, const std::string& value);
  void set_option(const std::string& attribute, const std::string& value);
  void set_compiler(const std::string& attribute, const std::string& value);
  // Prepends the base's qpos (7 numbers) and qvel (6 zeros) to every <key> that gives them (after
  // a free joint was added in front of every other joint).
  void prepend_base_to_keys(const std::string& base_qpos);

  std::string text() const;

 private:
  tinyxml2::XMLElement* find(const char* element, const std::string& name) const;
  tinyxml2::XMLElement* child(tinyxml2::XMLElement* parent, const char* name, bool first = false);
  std::unique_ptr<tinyxml2::XMLDocument> doc_;
};

// Shortest decimal text of a double that reads back to the same value.
std::string number_text(double x);

}  // namespace frugal::model::mjcf
