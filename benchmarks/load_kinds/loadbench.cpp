// Cost of each kind of load on lavapipe: one dispatch of 1024 lanes, each summing n words
// of its own row (or, _uni, the same words in every lane); process CPU time per 8-lane load
// instruction, in cycles at the clock the imul chain measures. argv[1]: robustBufferAccess 0/1.
#include <vulkan/vulkan.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>
#include <algorithm>
#define CK(x) do { VkResult r_ = (x); if (r_ != VK_SUCCESS) { std::printf("%s failed %d\n", #x, r_); std::exit(1); } } while (0)
static double cpu() { timespec t; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static double ghz() {
  uint64_t x = 3; double t0 = cpu();
  for (int i = 0; i < 30000000; ++i) __asm__ volatile("imul %0, %0" : "+r"(x));
  return 3.0 * 30000000 / ((cpu() - t0) * 1e9);
}
int main(int argc, char** argv) {
  const bool robust = argc > 1 && std::atoi(argv[1]);
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO}; app.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO}; ici.pApplicationInfo = &app;
  VkInstance inst; CK(vkCreateInstance(&ici, nullptr, &inst));
  uint32_t n = 1; VkPhysicalDevice pd; vkEnumeratePhysicalDevices(inst, &n, &pd);
  float prio = 1; VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO}; q.queueCount = 1; q.pQueuePriorities = &prio;
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES}; f12.bufferDeviceAddress = 1;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2}; f2.pNext = &f12; f2.features.shaderInt64 = 1; f2.features.robustBufferAccess = robust;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO}; dci.pNext = &f2; dci.queueCreateInfoCount = 1; dci.pQueueCreateInfos = &q;
  VkDevice dev; CK(vkCreateDevice(pd, &dci, nullptr, &dev));
  VkQueue queue; vkGetDeviceQueue(dev, 0, 0, &queue);
  auto buffer = [&](VkDeviceSize size, VkBufferUsageFlags use, VkBuffer& b, void** map) {
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO}; bi.size = size; bi.usage = use | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
    CK(vkCreateBuffer(dev, &bi, nullptr, &b));
    VkMemoryRequirements mr; vkGetBufferMemoryRequirements(dev, b, &mr);
    VkMemoryAllocateFlagsInfo fi{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO}; fi.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO}; ai.pNext = &fi; ai.allocationSize = mr.size; ai.memoryTypeIndex = 0;
    VkDeviceMemory m; CK(vkAllocateMemory(dev, &ai, nullptr, &m)); CK(vkBindBufferMemory(dev, b, m, 0)); CK(vkMapMemory(dev, m, 0, size, 0, map));
    VkBufferDeviceAddressInfo di{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO}; di.buffer = b; return vkGetBufferDeviceAddress(dev, &di);
  };
  const uint32_t lanes = 1024, words = 4096, stride = 4096;
  const VkDeviceSize bytes = VkDeviceSize(lanes) * stride * 4;
  VkBuffer data, out, ubo; void *dm, *om, *um;
  uint64_t da = buffer(bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT, data, &dm);
  uint64_t oa = buffer(lanes * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, out, &om);
  buffer(65536, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, ubo, &um);
  for (size_t i = 0; i < bytes / 4; ++i) static_cast<float*>(dm)[i] = float(i % 7);
  std::memset(um, 0, 65536);
  VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO}; vi.buffer = data; vi.format = VK_FORMAT_R32G32B32A32_SFLOAT; vi.range = bytes;
  VkBufferView view; CK(vkCreateBufferView(dev, &vi, nullptr, &view));
  VkDescriptorSetLayoutBinding bind[5] = {{0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
                                          {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
                                          {2, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
                                          {3, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
                                          {4, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
  VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO}; sli.bindingCount = 5; sli.pBindings = bind;
  VkDescriptorSetLayout sl; CK(vkCreateDescriptorSetLayout(dev, &sli, nullptr, &sl));
  VkDescriptorPoolSize ps[4] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2}, {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1}, {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, 1}, {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO}; pi.maxSets = 1; pi.poolSizeCount = 4; pi.pPoolSizes = ps;
  VkDescriptorPool pool; CK(vkCreateDescriptorPool(dev, &pi, nullptr, &pool));
  VkDescriptorSetAllocateInfo sai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO}; sai.descriptorPool = pool; sai.descriptorSetCount = 1; sai.pSetLayouts = &sl;
  VkDescriptorSet set; CK(vkAllocateDescriptorSets(dev, &sai, &set));
  VkDescriptorBufferInfo sb{data, 0, VK_WHOLE_SIZE}, ub{ubo, 0, 65536};
  VkWriteDescriptorSet w[5];
  for (int i = 0; i < 5; ++i) { w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}; w[i].dstSet = set; w[i].dstBinding = i; w[i].descriptorCount = 1; w[i].descriptorType = bind[i].descriptorType; }
  w[0].pBufferInfo = &sb; w[1].pBufferInfo = &sb; w[2].pTexelBufferView = &view; w[3].pTexelBufferView = &view; w[4].pBufferInfo = &ub;
  vkUpdateDescriptorSets(dev, 5, w, 0, nullptr);
  VkPushConstantRange pcr{VK_SHADER_STAGE_COMPUTE_BIT, 0, 24};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO}; pli.setLayoutCount = 1; pli.pSetLayouts = &sl; pli.pushConstantRangeCount = 1; pli.pPushConstantRanges = &pcr;
  VkPipelineLayout layout; CK(vkCreatePipelineLayout(dev, &pli, nullptr, &layout));
  VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO}; cpi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  VkCommandPool cp; CK(vkCreateCommandPool(dev, &cpi, nullptr, &cp));
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO}; cai.commandPool = cp; cai.commandBufferCount = 1;
  VkCommandBuffer cb; CK(vkAllocateCommandBuffers(dev, &cai, &cb));
  const double clock = ghz();
  std::printf("robustBufferAccess %s, clock %.2f GHz (imul chain); cycles per 8-lane load instruction (CPU time of all threads)\n", robust ? "on" : "off", clock);
  for (int a = 2; a < argc; ++a) {
    std::string name = argv[a];
    std::ifstream f(name + ".spv", std::ios::binary); std::vector<char> code((std::istreambuf_iterator<char>(f)), {});
    VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO}; mi.codeSize = code.size(); mi.pCode = reinterpret_cast<uint32_t*>(code.data());
    VkShaderModule mod; CK(vkCreateShaderModule(dev, &mi, nullptr, &mod));
    VkComputePipelineCreateInfo cpci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO}; cpci.layout = layout;
    cpci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, mod, "main"};
    VkPipeline pipe; CK(vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &cpci, nullptr, &pipe));
    struct { uint64_t data, out; uint32_t n, stride; } pc{da, oa, words, stride};
    const uint32_t per_load = name.find("128") != std::string::npos ? 4 : name.find("64") != std::string::npos ? 2 : 1;
    std::vector<double> cyc;
    for (int rep = 0; rep < 5; ++rep) {
      vkResetCommandBuffer(cb, 0);
      VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO}; vkBeginCommandBuffer(cb, &bi);
      vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipe);
      vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, nullptr);
      vkCmdPushConstants(cb, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 24, &pc);
      vkCmdDispatch(cb, lanes / 64, 1, 1);
      vkEndCommandBuffer(cb);
      VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO}; si.commandBufferCount = 1; si.pCommandBuffers = &cb;
      double t0 = cpu(); CK(vkQueueSubmit(queue, 1, &si, VK_NULL_HANDLE)); CK(vkQueueWaitIdle(queue)); double t = cpu() - t0;
      cyc.push_back(t * clock * 1e9 / (double(lanes) / 8 * words / per_load));
    }
    std::sort(cyc.begin(), cyc.end());
    std::printf("  %-14s %3u-bit: median %6.1f  best %6.1f cycles per 8-lane load, %5.2f per word\n", name.c_str(), per_load * 32, cyc[2], cyc[0], cyc[2] / per_load / 8);
    vkDestroyPipeline(dev, pipe, nullptr); vkDestroyShaderModule(dev, mod, nullptr);
  }
  return 0;
}
