// The lavapipe driver (lavapipe.hpp): the same frame plan as softvk's
// executor, through the Vulkan loader, with the GLSL twins.
#include "softvk/conformance/lavapipe.hpp"
#include "softvk/pipeline/mutation.hpp"

#include <cstdlib>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <vulkan/vulkan.h>

#include "softvk/conformance/spirv.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/scene/shader_pairs.hpp"

namespace softvk::conformance {
namespace {

using scene::FramePlan;
using scene::PlanPass;

class Failed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void vk(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw Failed(std::string("lavapipe: ") + what + " failed (VkResult " + std::to_string(r) + ")");
}

// A zeroed Vulkan struct with its sType set.
template <class T>
T make(VkStructureType type) {
  T t{};
  t.sType = type;
  return t;
}

constexpr const char* kLavapipeIcd = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";

struct Validation {
  uint32_t errors = 0;
  std::string first;
};

VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
                                         const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    auto* v = static_cast<Validation*>(user);
    if (v->errors++ == 0) v->first = data->pMessage ? data->pMessage : "?";
  }
  return VK_FALSE;
}

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
};
struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, levels = 1;
};

VkImageAspectFlags aspectOf(VkFormat f) {
  if (f == VK_FORMAT_D24_UNORM_S8_UINT) return VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT;
  return f == VK_FORMAT_D32_SFLOAT || f == VK_FORMAT_D16_UNORM ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

// The specialization constants of the GLSL twins (shaders/glsl/common.glsl,
// by constant_id), 4 bytes each: the values of the uniforms they stand for.
constexpr uint32_t kSpecializationConstants = 8;
struct Specialization {
  std::array<uint32_t, kSpecializationConstants> values{};
  bool operator==(const Specialization&) const = default;
};

Specialization specialization(const FramePlan& plan, const scene::PlanPipeline& pp, const scene::PlanObject& o) {
  const shaders::FrameUniforms& f = plan.frame;
  const auto lights = std::min(static_cast<uint32_t>(f.params.x), shaders::kMaxLights);
  uint32_t shadowLights = 0;
  for (uint32_t i = 0; i < lights; ++i) shadowLights |= f.lights[i].attenuation.w != 0.0f ? 1u << i : 0u;
  const Vec4<float>& op = o.uniforms.params;
  Specialization s;
  s.values = {pp.shadows ? 1u : 0u,                               // 0 SHADOWS: the shadow lookups
              static_cast<uint32_t>(mutation::active()),           // 1 MUTANT: the planted bug of a mutants build
              lights,                                              // 2 LIGHT_COUNT
              shadowLights,                                        // 3 SHADOW_LIGHTS
              op.x != 0.0f ? 1u : 0u,                              // 4 VERTEX_COLORS
              static_cast<uint32_t>(static_cast<int32_t>(op.y)),  // 5 STAGE0_MODE
              static_cast<uint32_t>(static_cast<int32_t>(op.z)),  // 6 STAGE1_MODE
              op.w != 0.0f ? 1u : 0u};                             // 7 UNLIT
  return s;
}

class Driver {
 public:
  Driver(const FramePlan& plan, const LavapipeOptions& opt) : plan_(plan), opt_(opt) {}
  ~Driver() { destroy(); }

  LavapipeOutput run() {
    createInstance();
    pickDevice();
    createDevice();
    createLayouts();
    createResources();
    createPipelines();
    const VkCommandBuffer frame = record(opt_.timedFramesStoreDepth);
    std::vector<double> frameMs;
    auto fi = make<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
    VkFence fence;
    vk(vkCreateFence(device_, &fi, nullptr, &fence), "vkCreateFence");
    auto si = make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
    si.commandBufferCount = 1;
    si.pCommandBuffers = &frame;
    for (uint32_t f = 0; f < opt_.warmupFrames + std::max(opt_.frames, 1u); ++f) {
      const auto t0 = std::chrono::steady_clock::now();
      vk(vkQueueSubmit(queue_, 1, &si, fence), "vkQueueSubmit");
      vk(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (f >= opt_.warmupFrames) frameMs.push_back(ms);
      vk(vkResetFences(device_, 1, &fence), "vkResetFences");
    }
    vkFreeCommandBuffers(device_, pool_, 1, &frame);
    if (!opt_.timedFramesStoreDepth) {  // once more, storing depth and stencil for the output
      const VkCommandBuffer stored = record(true);
      si.pCommandBuffers = &stored;
      vk(vkQueueSubmit(queue_, 1, &si, fence), "vkQueueSubmit");
      vk(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
      vkFreeCommandBuffers(device_, pool_, 1, &stored);
    }
    vkDestroyFence(device_, fence, nullptr);
    LavapipeOutput out;
    out.image = readBack();
    out.image.frameMs = frameMs;
    out.image.renderMs = frameMs.back();
    out.deviceName = deviceName_;
    out.driverName = driverName_;
    out.driverInfo = driverInfo_;
    out.validationErrors = validation_.errors;
    out.firstValidationError = validation_.first;
    return out;
  }

 private:
  // ----------------------------------------------------------- instance --
  void createInstance() {
    if (std::getenv("VK_DRIVER_FILES") == nullptr && std::getenv("VK_ICD_FILENAMES") == nullptr) {
      if (!std::filesystem::exists(kLavapipeIcd)) {
        throw Failed(std::string("lavapipe is not installed (no ") + kLavapipeIcd +
                     "): install the Debian package mesa-vulkan-drivers (scripts/install-deps does)");
      }
      setenv("VK_DRIVER_FILES", kLavapipeIcd, 0);
      setenv("VK_ICD_FILENAMES", kLavapipeIcd, 0);
    }
    setenv("LP_NUM_THREADS", std::to_string(opt_.threads).c_str(), 1);
    auto app = make<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
    app.pApplicationName = "softvk conformance";
    app.apiVersion = VK_API_VERSION_1_3;
    std::vector<const char*> layers, extensions;
    if (opt_.validation) {
      layers.push_back("VK_LAYER_KHRONOS_validation");
      extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    auto messenger = make<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
    messenger.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
    messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
    messenger.pfnUserCallback = onMessage;
    messenger.pUserData = &validation_;
    auto ci = make<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
    ci.pNext = opt_.validation ? &messenger : nullptr;
    ci.pApplicationInfo = &app;
    ci.enabledLayerCount = static_cast<uint32_t>(layers.size());
    ci.ppEnabledLayerNames = layers.data();
    ci.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    ci.ppEnabledExtensionNames = extensions.data();
    const VkResult r = vkCreateInstance(&ci, nullptr, &instance_);
    if (r == VK_ERROR_LAYER_NOT_PRESENT) throw Failed("lavapipe: the validation layer is missing: install vulkan-validationlayers");
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER) throw Failed("lavapipe: no Vulkan 1.3 driver found: install mesa-vulkan-drivers");
    vk(r, "vkCreateInstance");
    if (opt_.validation) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      if (create != nullptr) vk(create(instance_, &messenger, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }
  }

  void pickDevice() {
    uint32_t n = 0;
    vk(vkEnumeratePhysicalDevices(instance_, &n, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> devices(n);
    vk(vkEnumeratePhysicalDevices(instance_, &n, devices.data()), "vkEnumeratePhysicalDevices");
    for (VkPhysicalDevice d : devices) {
      auto driver = make<VkPhysicalDeviceDriverProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES);
      auto props = make<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
      props.pNext = &driver;
      vkGetPhysicalDeviceProperties2(d, &props);
      if (props.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU && std::string(driver.driverName) == "llvmpipe") {
        physical_ = d;
        deviceName_ = props.properties.deviceName;
        driverName_ = driver.driverName;
        driverInfo_ = driver.driverInfo;
        return;
      }
    }
    throw Failed("lavapipe: no llvmpipe CPU device among " + std::to_string(n) + " Vulkan devices: install mesa-vulkan-drivers");
  }

  void createDevice() {
    const float priority = 1.0f;
    auto q = make<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
    q.queueFamilyIndex = 0;
    q.queueCount = 1;
    q.pQueuePriorities = &priority;
    // Bresenham lines (LineMode::Bresenham) through VK_EXT_line_rasterization.
    auto lines = make<VkPhysicalDeviceLineRasterizationFeaturesEXT>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_LINE_RASTERIZATION_FEATURES_EXT);
    lines.bresenhamLines = VK_TRUE;
    auto v13 = make<VkPhysicalDeviceVulkan13Features>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES);
    v13.pNext = &lines;
    v13.dynamicRendering = VK_TRUE;
    auto features = make<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2);
    features.pNext = &v13;
    features.features.fillModeNonSolid = VK_TRUE;
    features.features.depthClamp = VK_TRUE;
    features.features.depthBiasClamp = VK_TRUE;
    features.features.wideLines = VK_TRUE;
    features.features.largePoints = VK_TRUE;
    auto ci = make<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
    ci.pNext = &features;
    ci.queueCreateInfoCount = 1;
    ci.pQueueCreateInfos = &q;
    const char* extensions[] = {VK_EXT_LINE_RASTERIZATION_EXTENSION_NAME};
    ci.enabledExtensionCount = 1;
    ci.ppEnabledExtensionNames = extensions;
    vk(vkCreateDevice(physical_, &ci, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, 0, 0, &queue_);
    auto pool = make<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
    pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    vk(vkCreateCommandPool(device_, &pool, nullptr, &pool_), "vkCreateCommandPool");
  }

  // ----------------------------------------------------------- memory --
  uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags want) {
    VkPhysicalDeviceMemoryProperties mp;
    vkGetPhysicalDeviceMemoryProperties(physical_, &mp);
    for (uint32_t i = 0; i < mp.memoryTypeCount; ++i) {
      if ((bits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) return i;
    }
    throw Failed("lavapipe: no suitable memory type");
  }

  Buffer buffer(VkDeviceSize size, VkBufferUsageFlags usage, const void* data = nullptr) {
    Buffer b;
    b.size = std::max<VkDeviceSize>(size, 4);
    auto ci = make<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
    ci.size = b.size;
    ci.usage = usage;
    vk(vkCreateBuffer(device_, &ci, nullptr, &b.buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, b.buffer, &req);
    auto ai = make<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    vk(vkAllocateMemory(device_, &ai, nullptr, &b.memory), "vkAllocateMemory");
    vk(vkBindBufferMemory(device_, b.buffer, b.memory, 0), "vkBindBufferMemory");
    if (data != nullptr) {
      void* p;
      vk(vkMapMemory(device_, b.memory, 0, size, 0, &p), "vkMapMemory");
      std::memcpy(p, data, size);
      vkUnmapMemory(device_, b.memory);
    }
    buffers_.push_back(b);
    return b;
  }

  Image image(VkFormat format, uint32_t w, uint32_t h, uint32_t levels, VkImageUsageFlags usage) {
    Image im;
    im.format = format;
    im.width = w;
    im.height = h;
    im.levels = levels;
    auto ci = make<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = format;
    ci.extent = {w, h, 1};
    ci.mipLevels = levels;
    ci.arrayLayers = 1;
    ci.samples = VK_SAMPLE_COUNT_1_BIT;
    ci.tiling = VK_IMAGE_TILING_OPTIMAL;
    ci.usage = usage;
    vk(vkCreateImage(device_, &ci, nullptr, &im.image), "vkCreateImage");
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device_, im.image, &req);
    auto ai = make<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    vk(vkAllocateMemory(device_, &ai, nullptr, &im.memory), "vkAllocateMemory");
    vk(vkBindImageMemory(device_, im.image, im.memory, 0), "vkBindImageMemory");
    auto vi = make<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
    vi.image = im.image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format;
    vi.subresourceRange = {aspectOf(format), 0, levels, 0, 1};
    vk(vkCreateImageView(device_, &vi, nullptr, &im.view), "vkCreateImageView");
    images_.push_back(im);
    return im;
  }

  // A primary command buffer from the pool, begun.
  VkCommandBuffer beginCommandBuffer(VkCommandBufferUsageFlags flags) {
    auto ai = make<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cb;
    vk(vkAllocateCommandBuffers(device_, &ai, &cb), "vkAllocateCommandBuffers");
    auto bi = make<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
    bi.flags = flags;
    vk(vkBeginCommandBuffer(cb, &bi), "vkBeginCommandBuffer");
    return cb;
  }

  // One-off command buffers for uploads.
  template <class F>
  void immediate(F f) {
    VkCommandBuffer cb = beginCommandBuffer(VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT);
    f(cb);
    vk(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
    submitAndWait(cb);
    vkFreeCommandBuffers(device_, pool_, 1, &cb);
  }

  void submitAndWait(VkCommandBuffer cb) {
    auto si = make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cb;
    vk(vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE), "vkQueueSubmit");
    vk(vkQueueWaitIdle(queue_), "vkQueueWaitIdle");
  }

  static void barrier(VkCommandBuffer cb, const Image& im, VkImageLayout from, VkImageLayout to, uint32_t levels = 1) {
    auto b = make<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
    b.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = im.image;
    b.subresourceRange = {aspectOf(im.format), 0, levels, 0, 1};
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0, nullptr, 1, &b);
  }

  Image texture(const scene::TextureImage& t) {
    const auto levels = static_cast<uint32_t>(t.levels.size());
    Image im = image(t.format, t.width, t.height, levels, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
    immediate([&](VkCommandBuffer cb) {
      barrier(cb, im, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, levels);
      for (uint32_t l = 0; l < levels; ++l) {
        const Buffer staging = buffer(t.levels[l].size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, t.levels[l].data());
        VkBufferImageCopy c{};
        c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, l, 0, 1};
        c.imageExtent = {std::max(1u, t.width >> l), std::max(1u, t.height >> l), 1};
        vkCmdCopyBufferToImage(cb, staging.buffer, im.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &c);
      }
      barrier(cb, im, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, levels);
    });
    return im;
  }

  VkSampler sampler(const SamplerCreateInfo& s) {
    auto ci = make<VkSamplerCreateInfo>(VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO);
    ci.magFilter = s.magFilter;
    ci.minFilter = s.minFilter;
    ci.mipmapMode = s.mipmapMode;
    ci.addressModeU = s.addressModeU;
    ci.addressModeV = s.addressModeV;
    ci.addressModeW = s.addressModeW;
    ci.mipLodBias = s.mipLodBias;
    ci.compareEnable = s.compareEnable;
    ci.compareOp = s.compareOp;
    ci.minLod = s.minLod;
    ci.maxLod = s.maxLod;
    ci.borderColor = s.borderColor;
    VkSampler out;
    vk(vkCreateSampler(device_, &ci, nullptr, &out), "vkCreateSampler");
    samplers_.push_back(out);
    return out;
  }

  // ------------------------------------------------------- descriptors --
  void createLayouts() {
    const VkShaderStageFlags stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    const VkDescriptorSetLayoutBinding frame[2] = {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
                                                   {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, shaders::kMaxLights, stages, nullptr}};
    const VkDescriptorSetLayoutBinding object[3] = {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, stages, nullptr},
                                                    {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages, nullptr},
                                                    {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stages, nullptr}};
    auto li = make<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    li.bindingCount = 2;
    li.pBindings = frame;
    vk(vkCreateDescriptorSetLayout(device_, &li, nullptr, &frameLayout_), "frame set layout");
    li.bindingCount = 3;
    li.pBindings = object;
    vk(vkCreateDescriptorSetLayout(device_, &li, nullptr, &objectLayout_), "object set layout");
    const VkDescriptorSetLayout sets[2] = {frameLayout_, objectLayout_};
    const VkPushConstantRange push{stages, 0, scene::kPlanPushConstantBytes};
    auto pi = make<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    pi.setLayoutCount = 2;
    pi.pSetLayouts = sets;
    pi.pushConstantRangeCount = 1;
    pi.pPushConstantRanges = &push;
    vk(vkCreatePipelineLayout(device_, &pi, nullptr, &layout_), "pipeline layout");
    const uint32_t objects = static_cast<uint32_t>(plan_.objects.size());
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 2 + objects},
                                           {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2 * shaders::kMaxLights + 2 * objects}};
    auto dp = make<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    dp.maxSets = 2 + objects;
    dp.poolSizeCount = 2;
    dp.pPoolSizes = sizes;
    vk(vkCreateDescriptorPool(device_, &dp, nullptr, &descriptorPool_), "descriptor pool");
  }

  VkDescriptorSet allocateSet(VkDescriptorSetLayout layout) {
    auto ai = make<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    ai.descriptorPool = descriptorPool_;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    VkDescriptorSet set;
    vk(vkAllocateDescriptorSets(device_, &ai, &set), "vkAllocateDescriptorSets");
    return set;
  }

  void writeSet(VkDescriptorSet set, uint32_t binding, const Buffer& ubo, std::span<const VkDescriptorImageInfo> images,
                uint32_t imageBinding) {
    VkDescriptorBufferInfo bi{ubo.buffer, 0, VK_WHOLE_SIZE};
    std::vector<VkWriteDescriptorSet> writes;
    auto w = make<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = set;
    w.dstBinding = binding;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    w.pBufferInfo = &bi;
    writes.push_back(w);
    if (!images.empty()) {
      auto iw = make<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
      iw.dstSet = set;
      iw.dstBinding = imageBinding;
      iw.descriptorCount = static_cast<uint32_t>(images.size());
      iw.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
      iw.pImageInfo = images.data();
      writes.push_back(iw);
    }
    vkUpdateDescriptorSets(device_, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
  }

  // --------------------------------------------------------- resources --
  void createResources() {
    scene::TextureImage whiteImage = scene::makeChecker(1, 1, {1, 1, 1}, {1, 1, 1}, false);
    const Image white = texture(whiteImage);
    const VkSampler plain = sampler(SamplerCreateInfo{});
    SamplerCreateInfo cmp;
    cmp.compareEnable = true;
    cmp.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    cmp.addressModeU = cmp.addressModeV = cmp.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    cmp.magFilter = cmp.minFilter = plan_.pcf ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    const VkSampler shadow = sampler(cmp);
    // A 1x1 depth map at 1.0 for lights without shadows.
    const Image noShadow = image(VK_FORMAT_D32_SFLOAT, 1, 1, 1, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
    immediate([&](VkCommandBuffer cb) {
      barrier(cb, noShadow, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
      const VkClearDepthStencilValue one{1.0f, 0};
      const VkImageSubresourceRange r{VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
      vkCmdClearDepthStencilImage(cb, noShadow.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &one, 1, &r);
      barrier(cb, noShadow, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    });
    std::vector<std::pair<VkImageView, VkSampler>> textures;
    for (const scene::PlanTexture& t : plan_.textures) textures.push_back({texture(t.image).view, sampler(t.sampler)});
    for (const scene::PlanObject& o : plan_.objects) {
      Obj g;
      if (!o.vertices.empty()) g.vertices = buffer(o.vertices.size() * sizeof(scene::PlanVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, o.vertices.data());
      if (!o.corners.empty()) g.corners = buffer(o.corners.size() * sizeof(scene::PlanCorners), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, o.corners.data());
      if (!o.indices.empty()) g.indices = buffer(o.indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, o.indices.data());
      const Buffer ubo = buffer(sizeof(o.uniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &o.uniforms);
      g.set = allocateSet(objectLayout_);
      VkDescriptorImageInfo imgs[2];
      for (int k = 0; k < 2; ++k) {
        const auto [view, smp] = o.textures[k] >= 0 ? textures[static_cast<size_t>(o.textures[k])] : std::pair{white.view, plain};
        imgs[k] = {smp, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      }
      writeSet(g.set, 0, ubo, imgs, 1);
      objects_.push_back(g);
    }
    for (uint32_t i = 0; i < shaders::kMaxLights; ++i) {
      shadowMaps_[i] = plan_.shadowMapSize[i] == 0 ? Image{}
                                                   : image(VK_FORMAT_D32_SFLOAT, plan_.shadowMapSize[i], plan_.shadowMapSize[i], 1,
                                                           VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT);
    }
    const Buffer frameUbo = buffer(sizeof(plan_.frame), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &plan_.frame);
    for (int which = 0; which < 2; ++which) {  // 0: main pass, 1: shadow passes (stand-ins only)
      VkDescriptorSet set = allocateSet(frameLayout_);
      std::array<VkDescriptorImageInfo, shaders::kMaxLights> maps;
      for (uint32_t i = 0; i < shaders::kMaxLights; ++i) {
        const VkImageView v = (which == 0 && shadowMaps_[i].image) ? shadowMaps_[i].view : noShadow.view;
        maps[i] = {shadow, v, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      }
      writeSet(set, 0, frameUbo, maps, 1);
      (which == 0 ? frameSet_ : shadowPassSet_) = set;
    }
    const scene::ImageSettings& im = plan_.image;
    color_ = image(im.format, im.width, im.height, 1, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    depth_ = image(plan_.depthFormat, im.width, im.height, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  }

  // ---------------------------------------------------------- pipelines --
  VkShaderModule module(const std::string& name) {  // e.g. "phong.frag", "phong.frag+uc"
    const std::span<const uint32_t> code = spirvModule(name);
    if (code.empty()) throw Failed("lavapipe: no SPIR-V module '" + name + "'");
    return module(code);
  }
  VkShaderModule module(std::span<const uint32_t> code) {
    for (const auto& [words, m] : moduleOf_) {
      if (words == code.data()) return m;
    }
    auto ci = make<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    ci.codeSize = code.size_bytes();
    ci.pCode = code.data();
    VkShaderModule m;
    vk(vkCreateShaderModule(device_, &ci, nullptr, &m), "vkCreateShaderModule");
    modules_.push_back(m);
    moduleOf_.emplace_back(code.data(), m);
    return m;
  }

  // The modules of a pipeline: the benchmark's replacement if it has one,
  // else the GLSL twins, in the compile-time variant without the varyings
  // the specialization leaves unread (shaders/glsl/common.glsl).
  std::pair<VkShaderModule, VkShaderModule> modules(const scene::PlanPipeline& pp, const Specialization& spec) {
    if (opt_.shaders) {
      if (const auto lean = opt_.shaders(plan_, pp)) return {module(lean->first), module(lean->second)};
    }
    const auto [vsName, fsName] = twinNames(pp.shaders);
    const bool untextured = spec.values[5] == 0 && spec.values[6] == 0, noColors = spec.values[4] == 0;
    const std::string variant = !untextured ? "" : noColors ? "+uc" : "+u";
    return {module(vsName + variant), module(fsName + variant)};
  }

  // The pipeline of a draw, specialized to its frame and object (made once
  // per distinct specialization).
  VkPipeline pipelineFor(const scene::PlanDraw& d) {
    const Specialization spec = specialization(plan_, plan_.pipelines[d.pipeline], plan_.objects[d.object]);
    for (const SpecializedPipeline& p : pipelines_) {
      if (p.index == d.pipeline && p.spec == spec) return p.pipeline;
    }
    pipelines_.push_back({d.pipeline, spec, createPipeline(plan_.pipelines[d.pipeline], spec)});
    return pipelines_.back().pipeline;
  }

  std::pair<const char*, const char*> twinNames(scene::ShaderPair p) const {
    const scene::ShaderPairInfo& i = scene::shaderPairInfo(p);
    if (i.unshadowedVertexTwin != nullptr && !scene::anyShadowingLight(plan_)) return {i.unshadowedVertexTwin, i.unshadowedFragmentTwin};
    return {i.vertexTwin, i.fragmentTwin};
  }

  void createPipelines() {
    for (const PlanPass& pass : plan_.passes) {
      for (const scene::PlanDraw& d : pass.draws) pipelineFor(d);
    }
  }

  // softvk's create-info, field by field, as Vulkan's.
  VkPipeline createPipeline(const scene::PlanPipeline& pp, const Specialization& constants) {
    {
      const GraphicsPipelineCreateInfo& s = pp.info;
      const auto [vsModule, fsModule] = modules(pp, constants);
      std::array<VkSpecializationMapEntry, kSpecializationConstants> entries;
      for (uint32_t i = 0; i < kSpecializationConstants; ++i) entries[i] = {i, 4 * i, 4};
      const VkSpecializationInfo spec{kSpecializationConstants, entries.data(), sizeof(constants.values), constants.values.data()};
      VkPipelineShaderStageCreateInfo stages[2] = {make<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO),
                                                   make<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO)};
      stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
      stages[0].module = vsModule;
      stages[0].pName = "main";
      stages[0].pSpecializationInfo = &spec;
      stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
      stages[1].module = fsModule;
      stages[1].pName = "main";
      stages[1].pSpecializationInfo = &spec;
      auto vi = make<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
      vi.vertexBindingDescriptionCount = static_cast<uint32_t>(s.vertexBindings.size());
      vi.pVertexBindingDescriptions = s.vertexBindings.data();
      // Only the attributes the vertex twin consumes (Vulkan warns about unused ones otherwise).
      std::vector<VkVertexInputAttributeDescription> attrs = s.vertexAttributes;
      vi.vertexAttributeDescriptionCount = static_cast<uint32_t>(attrs.size());
      vi.pVertexAttributeDescriptions = attrs.data();
      auto ia = make<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
      ia.topology = s.inputAssembly.topology;
      ia.primitiveRestartEnable = s.inputAssembly.primitiveRestartEnable;
      auto vp = make<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
      vp.viewportCount = vp.scissorCount = 1;
      vp.pViewports = &s.viewport;
      vp.pScissors = &s.scissor;
      auto rs = make<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
      rs.depthClampEnable = s.rasterization.depthClampEnable;
      rs.rasterizerDiscardEnable = s.rasterization.rasterizerDiscardEnable;
      rs.polygonMode = s.rasterization.polygonMode;
      rs.cullMode = s.rasterization.cullMode;
      rs.frontFace = s.rasterization.frontFace;
      rs.depthBiasEnable = s.rasterization.depthBiasEnable;
      rs.depthBiasConstantFactor = s.rasterization.depthBiasConstantFactor;
      rs.depthBiasClamp = s.rasterization.depthBiasClamp;
      rs.depthBiasSlopeFactor = s.rasterization.depthBiasSlopeFactor;
      rs.lineWidth = s.rasterization.lineWidth;
      auto line = make<VkPipelineRasterizationLineStateCreateInfoEXT>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_LINE_STATE_CREATE_INFO_EXT);
      line.lineRasterizationMode = VK_LINE_RASTERIZATION_MODE_BRESENHAM_EXT;
      if (s.rasterization.lineMode == LineMode::Bresenham) rs.pNext = &line;
      auto ms = make<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
      ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
      auto ds = make<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
      ds.depthTestEnable = s.depthStencil.depthTestEnable;
      ds.depthWriteEnable = s.depthStencil.depthWriteEnable;
      ds.depthCompareOp = s.depthStencil.depthCompareOp;
      ds.stencilTestEnable = s.depthStencil.stencilTestEnable;
      ds.front = s.depthStencil.front;
      ds.back = s.depthStencil.back;
      auto cb = make<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
      std::vector<VkPipelineColorBlendAttachmentState> blends = s.colorBlendAttachments;
      if (blends.empty()) {
        VkPipelineColorBlendAttachmentState def{};
        def.colorWriteMask = 0xf;
        blends.assign(s.rendering.colorAttachmentFormats.size(), def);
      }
      cb.attachmentCount = static_cast<uint32_t>(blends.size());
      cb.pAttachments = blends.data();
      std::memcpy(cb.blendConstants, s.blendConstants.data(), sizeof(cb.blendConstants));
      auto dyn = make<VkPipelineDynamicStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
      dyn.dynamicStateCount = static_cast<uint32_t>(s.dynamicStates.size());
      dyn.pDynamicStates = s.dynamicStates.data();
      auto ri = make<VkPipelineRenderingCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO);
      ri.colorAttachmentCount = static_cast<uint32_t>(s.rendering.colorAttachmentFormats.size());
      ri.pColorAttachmentFormats = s.rendering.colorAttachmentFormats.data();
      ri.depthAttachmentFormat = s.rendering.depthAttachmentFormat;
      ri.stencilAttachmentFormat = s.rendering.stencilAttachmentFormat;
      auto gi = make<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
      gi.pNext = &ri;
      gi.stageCount = 2;
      gi.pStages = stages;
      gi.pVertexInputState = &vi;
      gi.pInputAssemblyState = &ia;
      gi.pViewportState = &vp;
      gi.pRasterizationState = &rs;
      gi.pMultisampleState = &ms;
      gi.pDepthStencilState = &ds;
      gi.pColorBlendState = &cb;
      gi.pDynamicState = &dyn;
      gi.layout = layout_;
      VkPipeline p;
      vk(vkCreateGraphicsPipelines(device_, VK_NULL_HANDLE, 1, &gi, nullptr, &p), "vkCreateGraphicsPipelines");
      return p;
    }
  }

  // ------------------------------------------------------------ record --
  void beginPass(VkCommandBuffer cb, const Image* color, const Image& depth, uint32_t w, uint32_t h, const Vec4<float>& clear,
                 uint8_t clearStencil = 0, bool storeDepth = true) {
    auto ca = make<VkRenderingAttachmentInfo>(VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO);
    if (color != nullptr) {
      ca.imageView = color->view;
      ca.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
      ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      ca.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      ca.clearValue.color = {{clear.x, clear.y, clear.z, clear.w}};
    }
    auto da = make<VkRenderingAttachmentInfo>(VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO);
    da.imageView = depth.view;
    da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    da.storeOp = storeDepth ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
    da.clearValue.depthStencil = {1.0f, 0};
    auto ri = make<VkRenderingInfo>(VK_STRUCTURE_TYPE_RENDERING_INFO);
    ri.renderArea = {{0, 0}, {w, h}};
    ri.layerCount = 1;
    ri.colorAttachmentCount = color != nullptr ? 1 : 0;
    ri.pColorAttachments = &ca;
    ri.pDepthAttachment = &da;
    auto sa = da;
    sa.clearValue.depthStencil = {1.0f, clearStencil};
    if (depth.format == VK_FORMAT_D24_UNORM_S8_UINT) ri.pStencilAttachment = &sa;
    vkCmdBeginRendering(cb, &ri);
    const VkViewport viewport{0, 0, static_cast<float>(w), static_cast<float>(h), 0, 1};
    const VkRect2D scissor{{0, 0}, {w, h}};
    vkCmdSetViewport(cb, 0, 1, &viewport);
    vkCmdSetScissor(cb, 0, 1, &scissor);
  }

  void draw(VkCommandBuffer cb, const PlanPass& pass, const scene::PlanDraw& d) {
    const scene::PlanObject& o = plan_.objects[d.object];
    const Obj& g = objects_[d.object];
    if (o.vertices.empty()) return;
    const scene::PlanPipeline& pp = plan_.pipelines[d.pipeline];
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineFor(d));
    const VkDescriptorSet sets[2] = {pass.shadowPass ? shadowPassSet_ : frameSet_, g.set};
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 2, sets, 0, nullptr);
    const VkDeviceSize zero[2] = {0, 0};
    const VkBuffer bufs[2] = {g.vertices.buffer, g.corners.buffer};
    vkCmdBindVertexBuffers(cb, 0, pp.info.vertexBindings.size() == 2 ? 2 : 1, bufs, zero);
    if (o.indices.empty()) {
      vkCmdDraw(cb, static_cast<uint32_t>(o.vertices.size()), 1, 0, 0);
    } else {
      vkCmdBindIndexBuffer(cb, g.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
      vkCmdDrawIndexed(cb, static_cast<uint32_t>(o.indices.size()), 1, 0, 0, 0);
    }
  }

  // The frame's command buffer, recorded once and submitted once per frame
  // (storeDepth: its main passes store depth and stencil).
  VkCommandBuffer record(bool storeDepth) {
    VkCommandBuffer cb = beginCommandBuffer(0);
    {
      for (const PlanPass& pass : plan_.passes) {
        if (pass.shadowPass) {
          const Image& map = shadowMaps_[pass.light];
          barrier(cb, map, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
          beginPass(cb, nullptr, map, pass.width, pass.height, {});
          vkCmdSetDepthBias(cb, pass.biasConstant, pass.biasClamp, pass.biasSlope);
          vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                             scene::kPlanPushConstantBytes, &pass.pushConstants);
          for (const scene::PlanDraw& d : pass.draws) draw(cb, pass, d);
          vkCmdEndRendering(cb);
          barrier(cb, map, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
          continue;
        }
        barrier(cb, color_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
        barrier(cb, depth_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        beginPass(cb, &color_, depth_, pass.width, pass.height, pass.clear, pass.clearStencil, storeDepth);
        for (const scene::PlanDraw& d : pass.draws) draw(cb, pass, d);
        vkCmdEndRendering(cb);
      }
    }
    vk(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
    return cb;
  }

  scene::RenderOutput readBack() {
    scene::RenderOutput out;
    const scene::ImageSettings& im = plan_.image;
    out.width = im.width;
    out.height = im.height;
    out.format = im.format;
    out.triangles = plan_.triangles;
    const uint32_t texel = formatInfo(im.format).texelBytes;
    const VkDeviceSize colorBytes = VkDeviceSize{im.width} * im.height * texel, depthBytes = VkDeviceSize{im.width} * im.height * 4;
    const Buffer colorBuf = buffer(colorBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    const Buffer depthBuf = buffer(depthBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    const bool hasStencil = plan_.depthFormat == VK_FORMAT_D24_UNORM_S8_UINT;
    const VkDeviceSize stencilBytes = VkDeviceSize{im.width} * im.height;
    const Buffer stencilBuf = buffer(stencilBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    immediate([&](VkCommandBuffer cb) {
      barrier(cb, color_, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
      barrier(cb, depth_, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
      VkBufferImageCopy c{};
      c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      c.imageExtent = {im.width, im.height, 1};
      vkCmdCopyImageToBuffer(cb, color_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, colorBuf.buffer, 1, &c);
      c.imageSubresource.aspectMask = VK_IMAGE_ASPECT_DEPTH_BIT;
      vkCmdCopyImageToBuffer(cb, depth_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, depthBuf.buffer, 1, &c);
      if (hasStencil) {
        c.imageSubresource.aspectMask = VK_IMAGE_ASPECT_STENCIL_BIT;
        vkCmdCopyImageToBuffer(cb, depth_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, stencilBuf.buffer, 1, &c);
      }
    });
    void* p;
    vk(vkMapMemory(device_, colorBuf.memory, 0, colorBytes, 0, &p), "vkMapMemory");
    out.color.resize(colorBytes);
    std::memcpy(out.color.data(), p, colorBytes);
    vkUnmapMemory(device_, colorBuf.memory);
    vk(vkMapMemory(device_, depthBuf.memory, 0, depthBytes, 0, &p), "vkMapMemory");
    out.depth = scene::depthAsFloat(plan_.depthFormat, std::span(static_cast<const std::byte*>(p), depthBytes));
    vkUnmapMemory(device_, depthBuf.memory);
    if (hasStencil) {
      vk(vkMapMemory(device_, stencilBuf.memory, 0, stencilBytes, 0, &p), "vkMapMemory");
      out.stencil.resize(stencilBytes);
      std::memcpy(out.stencil.data(), p, stencilBytes);
      vkUnmapMemory(device_, stencilBuf.memory);
    }
    out.ok = true;
    return out;
  }

  void destroy() {
    if (device_ != VK_NULL_HANDLE) {
      vkDeviceWaitIdle(device_);
      for (const SpecializedPipeline& p : pipelines_) vkDestroyPipeline(device_, p.pipeline, nullptr);
      for (VkShaderModule m : modules_) vkDestroyShaderModule(device_, m, nullptr);
      for (VkSampler s : samplers_) vkDestroySampler(device_, s, nullptr);
      for (const Image& im : images_) {
        vkDestroyImageView(device_, im.view, nullptr);
        vkDestroyImage(device_, im.image, nullptr);
        vkFreeMemory(device_, im.memory, nullptr);
      }
      for (const Buffer& b : buffers_) {
        vkDestroyBuffer(device_, b.buffer, nullptr);
        vkFreeMemory(device_, b.memory, nullptr);
      }
      if (descriptorPool_) vkDestroyDescriptorPool(device_, descriptorPool_, nullptr);
      if (layout_) vkDestroyPipelineLayout(device_, layout_, nullptr);
      if (frameLayout_) vkDestroyDescriptorSetLayout(device_, frameLayout_, nullptr);
      if (objectLayout_) vkDestroyDescriptorSetLayout(device_, objectLayout_, nullptr);
      if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
      vkDestroyDevice(device_, nullptr);
    }
    if (messenger_ != VK_NULL_HANDLE) {
      auto destroyMessenger =
          reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroyMessenger != nullptr) destroyMessenger(instance_, messenger_, nullptr);
    }
    if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
  }

  struct Obj {
    Buffer vertices, corners, indices;
    VkDescriptorSet set = VK_NULL_HANDLE;
  };

  const FramePlan& plan_;
  LavapipeOptions opt_;
  Validation validation_;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout frameLayout_ = VK_NULL_HANDLE, objectLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool_ = VK_NULL_HANDLE;
  VkDescriptorSet frameSet_ = VK_NULL_HANDLE, shadowPassSet_ = VK_NULL_HANDLE;
  std::string deviceName_, driverName_, driverInfo_;
  std::vector<Buffer> buffers_;
  std::vector<Image> images_;
  std::vector<VkSampler> samplers_;
  std::vector<VkShaderModule> modules_;
  std::vector<std::pair<const uint32_t*, VkShaderModule>> moduleOf_;  // by the SPIR-V words they were made from
  struct SpecializedPipeline {
    uint32_t index;  // into plan_.pipelines
    Specialization spec;
    VkPipeline pipeline;
  };
  std::vector<SpecializedPipeline> pipelines_;
  std::vector<Obj> objects_;
  std::array<Image, shaders::kMaxLights> shadowMaps_{};
  Image color_, depth_;
};

}  // namespace

LavapipeOutput renderOnLavapipe(const FramePlan& plan, const LavapipeOptions& options) {
  if (std::string why = scene::checkPlanDepthFormat(plan); !why.empty()) {
    LavapipeOutput out;
    out.image.error = why;
    return out;
  }
  try {
    Driver d(plan, options);
    return d.run();
  } catch (const std::exception& e) {
    LavapipeOutput out;
    out.image.error = e.what();
    return out;
  }
}

}  // namespace softvk::conformance
